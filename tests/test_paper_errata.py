"""Each erratum of docs/paper-errata.md: the literal reading fails, the implemented one holds."""

import numpy as np
import pytest

from eyebench import paper
from eyebench.paper import errata

CAM = paper.PaperCamera(0.7, -0.5, 0.3, (250.0, -400.0, 600.0), 16.0, 90.0, -95.0, 320.0, 240.0)
CAM0 = paper.PaperCamera(0.7, -0.5, 0.0, (250.0, -400.0, 600.0), 16.0, 90.0, -95.0, 320.0, 240.0)
UV = np.random.default_rng(0).uniform(0, 640, (50, 2))


def test_E1_D_matrix():
    printed = errata.printed_D(CAM)
    assert printed.shape == (5, 4)  # cannot give the 4-vector (x', f, z', 1)
    u, v = 400.0, 100.0
    got = paper.D_matrix(CAM) @ [u, CAM.f, v, 1.0]
    np.testing.assert_allclose(got, [(u - CAM.u0) / CAM.Ku, CAM.f, (v - CAM.v0) / CAM.Kv, 1.0])


def test_E2_general_matrix_entry_0_3():
    product = paper.pixel_to_base_matrix(CAM)
    printed = errata.printed_general_matrix(CAM)
    diff = np.abs(printed - product)
    # mm: the printed c(theta) c(phi) is off by exactly (u0 / Ku) c(theta) (c(phi) - c(psi))
    expected = CAM.u0 / CAM.Ku * np.cos(CAM.theta) * abs(np.cos(CAM.phi) - np.cos(CAM.psi))
    assert diff[0, 3] == pytest.approx(expected, rel=1e-9)
    assert diff[0, 3] > 0.1
    mask = np.ones((4, 4), bool)
    mask[0, 3] = False
    assert diff[mask].max() < 1e-12  # every other entry as printed is right
    # with c(theta) c(psi) in place of c(theta) c(phi) the entry agrees
    ct, cs = np.cos(CAM.theta), np.cos(CAM.psi)
    st, sp, ss = np.sin(CAM.theta), np.sin(CAM.phi), np.sin(CAM.psi)
    fixed = printed[0, 3] + CAM.u0 / CAM.Ku * (ct * np.cos(CAM.phi) - ct * cs)
    assert fixed == pytest.approx(product[0, 3], abs=1e-12)
    assert st * sp * ss != 0  # the test exercises every term


def test_E3_f_theta_in_eq_2_2():
    literal = errata.printed_line_point(CAM0, UV)
    implemented = paper.image_point_in_base(CAM0, UV, psi_zero=True)
    # implemented reading agrees with eq (2-1) applied to (u, f, v, 1); the literal one does not
    M = paper.eq_2_1(CAM0)
    np.testing.assert_allclose(
        implemented,
        (np.column_stack([UV[:, 0], np.full(50, CAM0.f), UV[:, 1], np.ones(50)]) @ M.T)[:, :3],
    )
    assert np.abs(literal - implemented).max() > 1.0


def test_E4_f_phi_in_eqs_2_4_2_6_2_8():
    literal = errata.printed_z_of_2_6(CAM0, UV)
    implemented = paper.image_point_in_base(CAM0, UV, psi_zero=True)[:, 2]
    # f phi in place of f s(phi): off by f (phi - sin phi), 0.33 mm here, for every pixel
    np.testing.assert_allclose(
        literal - implemented, CAM0.f * (CAM0.phi - np.sin(CAM0.phi)), rtol=1e-9
    )
    assert np.abs(literal - implemented).min() > 0.1
    # the numerator of (2-3) (f theta s phi, read as f s phi) is the implemented z0
    cp, sp = np.cos(CAM0.phi), np.sin(CAM0.phi)
    np.testing.assert_allclose(
        CAM0.f * sp + UV[:, 1] / CAM0.Kv * cp - CAM0.v0 / CAM0.Kv * cp + CAM0.lens[2], implemented
    )


def test_E5_eliminated_form_of_3_1():
    rng = np.random.default_rng(1)
    X = rng.uniform(-300, 300, (30, 3))
    cam = paper.PaperCamera(
        0.4, -0.6, 0.05, (-300.0, -1500.0, 900.0), 16.0, 90.0, -95.0, 320.0, 240.0
    )
    P = paper.projection_matrix(cam)
    uv = paper.project(cam, X)
    res = errata.printed_eliminated_3_1(P, X, uv)
    assert np.abs(res[:, 0]).max() > 1.0  # a32 y y' is wrong
    np.testing.assert_allclose(res[:, 1], 0.0, atol=1e-9)  # the second row is right
    Xh = np.column_stack([X, np.ones(30)])
    np.testing.assert_allclose(np.einsum("nj,nj->n", P[0] - uv[:, :1] * P[2], Xh), 0.0, atol=1e-9)
    # the implemented DLT recovers P from these points
    np.testing.assert_allclose(paper.dlt_calibrate(X, uv), P, rtol=1e-9, atol=1e-12)


def test_E6_first_row_of_3_2():
    rng = np.random.default_rng(2)
    X = rng.uniform(-300, 300, (20, 3))
    c1 = paper.PaperCamera(
        0.3, -0.6, 0.0, (-400.0, -1500.0, 900.0), 16.0, 90.0, -95.0, 320.0, 240.0
    )
    c2 = paper.PaperCamera(
        -0.3, -0.6, 0.0, (500.0, -1500.0, 900.0), 16.0, 90.0, -95.0, 320.0, 240.0
    )
    A, B = paper.projection_matrix(c1), paper.projection_matrix(c2)
    uv1, uv2 = paper.project(c1, X), paper.project(c2, X)
    M, F = errata.printed_system_3_2(A, B, uv1, uv2)
    literal = np.array([np.linalg.lstsq(M[i], F[i], rcond=None)[0] for i in range(20)])
    assert np.abs(literal - X).max() > 1.0
    np.testing.assert_allclose(paper.triangulate(A, B, uv1, uv2), X, atol=1e-9 * 300)


def test_E7_P_is_not_square():
    """The printed V = P^-1 F: P is 4x3, so the solution is the least-squares one; with noise
    the four equations are inconsistent and no exact inverse exists."""
    rng = np.random.default_rng(3)
    c1 = paper.PaperCamera(
        0.3, -0.6, 0.0, (-400.0, -1500.0, 900.0), 16.0, 90.0, -95.0, 320.0, 240.0
    )
    c2 = paper.PaperCamera(
        -0.3, -0.6, 0.0, (500.0, -1500.0, 900.0), 16.0, 90.0, -95.0, 320.0, 240.0
    )
    A, B = paper.projection_matrix(c1), paper.projection_matrix(c2)
    X = rng.uniform(-300, 300, (1, 3))
    uv1 = paper.project(c1, X) + 0.5
    uv2 = paper.project(c2, X) - 0.5
    M, F = errata.printed_system_3_2(A, B, uv1, uv2)
    M[:, 0, 0] = A[0, 0] - A[2, 0] * uv1[:, 0]
    assert M.shape[1:] == (4, 3)
    V = paper.triangulate(A, B, uv1, uv2)[0]
    residual = M[0] @ V - F[0]
    assert np.abs(residual).max() > 1e-6  # inconsistent: no V solves all four exactly
    np.testing.assert_allclose(
        M[0].T @ residual, 0.0, atol=1e-6 * np.abs(M[0]).max() * np.abs(F).max()
    )
