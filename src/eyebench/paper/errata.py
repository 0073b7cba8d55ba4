"""The paper's formulas transcribed literally, typesetting errors included.

These exist only so that the tests can show each erratum of ``docs/paper-errata.md``: the
literal reading disagrees with the geometry (and with the paper's own other equations), the
implemented reading agrees. Nothing in the study uses them. Every function takes the same
arguments as its counterpart in :mod:`eyebench.paper` and reads the symbols exactly as printed
(``f theta c phi`` is read as the product ``f * theta * cos(phi)``).
"""

from __future__ import annotations

import numpy as np

from eyebench.paper.eye_in_hand import PaperCamera


def printed_D(cam: PaperCamera) -> np.ndarray:
    """E1: the D matrix as printed, a 5x4 array (it cannot multiply (u, f, v, 1) into 4 rows)."""
    Ku, Kv, u0, v0 = cam.Ku, cam.Kv, cam.u0, cam.v0
    return np.array(
        [
            [1.0, 0.0, 0.0, -u0 / Ku],
            [1.0 / Ku, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0 / Kv, -v0 / Kv],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def printed_general_matrix(cam: PaperCamera) -> np.ndarray:
    """E2: the expanded ``mu T1 T2 T3 D`` for general psi, typed as printed.

    Entry (0, 3) has ``c theta c phi`` where the product gives ``c theta c psi``.
    """
    ct, st = np.cos(cam.theta), np.sin(cam.theta)
    cp, sp = np.cos(cam.phi), np.sin(cam.phi)
    cs, ss = np.cos(cam.psi), np.sin(cam.psi)
    Ku, Kv, u0, v0 = cam.Ku, cam.Kv, cam.u0, cam.v0
    xl, yl, zl = cam.lens
    return np.array(
        [
            [
                (ct * cs + st * sp * ss) / Ku,
                -st * cp,
                (-ct * ss + st * sp * cs) / Kv,
                -u0 / Ku * (ct * cp + st * sp * ss) - v0 / Kv * (st * sp * cs - ct * ss) + xl,
            ],
            [
                (st * cs - ct * sp * ss) / Ku,
                ct * cp,
                (-st * ss - ct * sp * cs) / Kv,
                -u0 / Ku * (st * cs - ct * sp * ss) - v0 / Kv * (-st * ss - ct * sp * cs) + yl,
            ],
            [cp * ss / Ku, sp, cp * cs / Kv, -u0 / Ku * cp * ss - v0 / Kv * cp * cs + zl],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def printed_line_point(cam: PaperCamera, uv) -> np.ndarray:
    """E3: the vector of eq. (2-2) read literally: ``f theta c phi`` as ``f * theta * cos(phi)``.

    Returns shape (N, 3); the implemented reading (``f s theta c phi`` and so on) is
    :func:`eyebench.paper.image_point_in_base` with ``psi_zero=True``.
    """
    uv = np.asarray(uv, dtype=float)
    u, v = uv[:, 0], uv[:, 1]
    th, f = cam.theta, cam.f
    ct, st = np.cos(th), np.sin(th)
    cp, sp = np.cos(cam.phi), np.sin(cam.phi)
    Ku, Kv, u0, v0 = cam.Ku, cam.Kv, cam.u0, cam.v0
    xl, yl, zl = cam.lens
    x = u / Ku * ct - f * th * cp + v / Kv * st * sp - u0 / Ku * ct - v0 / Kv * st * sp + xl
    y = u / Ku * st + f * th * cp + v / Kv * (-ct * sp) - u0 / Ku * st - v0 / Kv * (-ct * sp) + yl
    z = f * th * sp + v / Kv * cp - v0 / Kv * cp + zl
    return np.column_stack([x, y, z])


def printed_z_of_2_6(cam: PaperCamera, uv) -> np.ndarray:
    """E4: the numerator of eqs. (2-4)/(2-6)/(2-8) as printed, ``f phi + ...`` (f * phi)."""
    uv = np.asarray(uv, dtype=float)
    v = uv[:, 1]
    cp = np.cos(cam.phi)
    return cam.f * cam.phi + v / cam.Kv * cp - cam.v0 / cam.Kv * cp + cam.lens[2]


def printed_eliminated_3_1(P, points, uv) -> np.ndarray:
    """E5: the two eliminated equations under eq. (3-1) as printed, residuals shape (N, 2).

    The first reads ``- a32 y y' - a33 z z'`` where elimination gives ``- a32 y x' - a33 z x'``.
    Section 3 has no image coordinate z', so ``a33 z z'`` can only be read as ``a33 z x'``;
    ``a32 y y'`` is a valid but wrong reading and is kept here.
    """
    a = np.asarray(P, dtype=float)
    x, y, z = np.asarray(points, dtype=float).T
    xp, yp = np.asarray(uv, dtype=float).T
    r1 = (
        a[0, 0] * x + a[0, 1] * y + a[0, 2] * z + a[0, 3]
        - a[2, 0] * x * xp - a[2, 1] * y * yp - a[2, 2] * z * xp - a[2, 3] * xp
    )  # fmt: skip
    r2 = (
        a[1, 0] * x + a[1, 1] * y + a[1, 2] * z + a[1, 3]
        - a[2, 0] * x * yp - a[2, 1] * y * yp - a[2, 2] * z * yp - a[2, 3] * yp
    )  # fmt: skip
    return np.column_stack([r1, r2])


def printed_system_3_2(A, B, uv1, uv2) -> tuple[np.ndarray, np.ndarray]:
    """E6: the 4x3 system of eq. (3-2) as printed, whose first entry is ``a12 - a31 x'``.

    Returns the stacked matrices (N, 4, 3) and right-hand sides (N, 4).
    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    uv1 = np.asarray(uv1, dtype=float)
    uv2 = np.asarray(uv2, dtype=float)
    rows, rhs = [], []
    for M, uv in ((A, uv1), (B, uv2)):
        for r, c in ((0, uv[:, 0]), (1, uv[:, 1])):
            rows.append(M[r, :3][None, :] - c[:, None] * M[2, :3][None, :])
            rhs.append(M[2, 3] * c - M[r, 3])
    mat = np.stack(rows, axis=1)
    mat[:, 0, 0] = A[0, 1] - A[2, 0] * uv1[:, 0]  # the printed a12 in place of a11
    return mat, np.stack(rhs, axis=1)
