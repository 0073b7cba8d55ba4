"""mrcal's two-view triangulators, behind the signature of :mod:`eyebench.baselines.triangulation`.

mrcal (https://mrcal.secretsauce.net) is the calibration toolkit whose triangulation routines
the field uses as reference implementations of Lee & Civera's mid2 and wmid2 and of
Lindstrom's ``niter2``; eyebench's own implementations are tested against them.

Conventions of mrcal (its docstrings): observation vectors are in each camera's own frame
(``v = K^-1 [u, v, 1]``, OpenCV camera frame, z forward), ``Rt01`` is a (4, 3) array, rotation
on top of translation, mapping camera-1 coordinates to camera-0 coordinates
(``x0 = R01 x1 + t01``), and the triangulated point is returned in camera-0 coordinates; the
Lee-Civera routines take ``v1`` already rotated into camera 0 and ``t01`` alone. mrcal returns
``(0, 0, 0)`` where the rays are parallel or divergent or the point lies behind a camera.

Here camera 0 is ``P1``; each P is split into ``K [R | t]`` by
:func:`eyebench.baselines.decompose_projection`. mrcal's Lindstrom works in normalised
coordinates ``(x/z, y/z)``, so it minimises the pixel error only for two cameras with equal,
square pixels and no skew (as the study's rig has); otherwise it differs from
:func:`eyebench.baselines.triangulate_lindstrom`, which works in pixels.

mrcal is imported when a function is first called: eyebench itself imports without it.
"""

from __future__ import annotations

import numpy as np

from eyebench._failures import finish, quiet_numerics
from eyebench.baselines.dlt import decompose_projection
from eyebench.baselines.triangulation import _checks, _setup

#: mrcal's triangulation routine per method.
MRCAL_ROUTINES = {
    "mid2": "triangulate_leecivera_mid2",
    "wmid2": "triangulate_leecivera_wmid2",
    "lindstrom": "triangulate_lindstrom",
}


def _mrcal():
    try:
        import mrcal
    except ImportError as exc:  # pragma: no cover - the venv installs mrcal
        raise ImportError(
            "mrcal is not installed: run `make venv` (it installs mrcal with --no-deps)"
        ) from exc
    return mrcal


def _triangulate(method: str, P1, P2, uv1, uv2, errors: str):
    mrcal = _mrcal()
    P1, P2, uv1, uv2, _, _ = _setup(P1, P2, uv1, uv2, errors)
    K1, R1, t1 = decompose_projection(P1)
    K2, R2, t2 = decompose_projection(P2)
    ones = np.ones((uv1.shape[0], 1))
    # mrcal's C kernels need C-contiguous (N, 3) arrays
    v0 = np.ascontiguousarray(np.linalg.solve(K1, np.hstack([uv1, ones]).T).T)
    v1 = np.ascontiguousarray(np.linalg.solve(K2, np.hstack([uv2, ones]).T).T)
    R01 = R1 @ R2.T
    t01 = t1 - R01 @ t2
    routine = getattr(mrcal, MRCAL_ROUTINES[method])
    if method == "lindstrom":
        m = routine(v0, v1, Rt01=np.vstack([R01, t01]))
    else:
        m = routine(v0, np.ascontiguousarray(v1 @ R01.T), t01)
    m = np.asarray(m, dtype=float).reshape(-1, 3)
    refused = np.all(m == 0.0, axis=1)
    X = (m - t1) @ R1  # camera 0 -> base: R1^T (m - t1)
    X[refused] = 0.0
    checks = _checks(
        P1,
        P2,
        uv1,
        uv2,
        X,
        extra=[
            (
                refused,
                "mrcal returned (0, 0, 0): the rays are parallel or divergent, or the point "
                "lies behind a camera",
            )
        ],
    )
    name = f"mrcal.{MRCAL_ROUTINES[method]}"
    return finish(X, errors, [(bad, f"{name}: {msg}") for bad, msg in checks])


@quiet_numerics
def triangulate_mrcal_mid2(
    P1, P2, uv1, uv2, errors: str = "raise"
) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """Triangulate with ``mrcal.triangulate_leecivera_mid2`` (Lee & Civera's mid2).

    Parameters and failures as :func:`eyebench.baselines.triangulate_opencv`, plus mrcal's
    refusal (``(0, 0, 0)``).

    Returns
    -------
    ndarray, shape (N, 3), mm
    """
    return _triangulate("mid2", P1, P2, uv1, uv2, errors)


@quiet_numerics
def triangulate_mrcal_wmid2(
    P1, P2, uv1, uv2, errors: str = "raise"
) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """Triangulate with ``mrcal.triangulate_leecivera_wmid2`` (Lee & Civera's wmid2).

    Parameters and failures as :func:`triangulate_mrcal_mid2`.

    Returns
    -------
    ndarray, shape (N, 3), mm
    """
    return _triangulate("wmid2", P1, P2, uv1, uv2, errors)


@quiet_numerics
def triangulate_mrcal_lindstrom(
    P1, P2, uv1, uv2, errors: str = "raise"
) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """Triangulate with ``mrcal.triangulate_lindstrom`` (Lindstrom's niter2, normalised coords).

    Parameters and failures as :func:`triangulate_mrcal_mid2`.

    Returns
    -------
    ndarray, shape (N, 3), mm
    """
    return _triangulate("lindstrom", P1, P2, uv1, uv2, errors)
