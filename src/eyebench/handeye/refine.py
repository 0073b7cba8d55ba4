"""Hand-eye refinement on the corners' reprojection error, started from a closed-form method.

The closed-form methods (:mod:`eyebench.handeye.calibrate`) fit ``A X = X B`` (or
``A X = Z B``) to poses that were themselves estimated: the board pose of each view is
``cv2.calibrateCamera``'s, whose error the methods weight as if it were a pose measurement. The
refinement instead minimises what was measured, the pixels of the board corners in every view
(Tabb & Ahmad Yousef 2017; Ali et al. 2019; Strobl & Hirzinger 2006 for the robot-world form):

    min over X, Z (and optionally K, dist) of  sum_i sum_j |uv_ij - project(K, dist,
        (G_i X)^-1 Z c_j)|^2

with ``G_i = flange2base`` (the reported robot poses, taken as exact), ``X = cam2flange`` of the
OpenCV camera frame, ``Z = board2base`` and the board corners ``c_j``. Levenberg-Marquardt
(``scipy.optimize.least_squares``, ``method="lm"``), or with a robust ``loss`` the trust-region
reflective method (``"trf"``). It starts from a closed-form result (label ``REPROJ(<method>)``,
:func:`refined_label`); the board pose of a hand-eye-only method's start is the best one given
its mount (the rotation mean of ``G_i X B_i`` and the mean of their translations,
:func:`eyebench.handeye.consistency.view_costs`).

Parameters are left perturbations of the start, ``R = exp([w]_x) R_0``, ``t = t_0 + dt``, for
the mount (rotation vector ``w`` in the flange frame) and the board (in the base frame), then
with ``intrinsics=True`` ``fx, fy, cx, cy`` and the distortion terms of the calibration's model.

Covariance: at the solution the Jacobian ``J`` of the pixel residuals (central differences, in
the same left perturbations re-centred on the solution) gives
``cov = s^2 (J^T J)^-1`` with ``s^2 = sum r^2 / (n - p)`` the residual variance per coordinate
(Gauss-Newton; exact to first order for the plain least squares, approximate with a robust
loss). Joint noise is not modelled: it inflates ``s^2`` (the robot poses are taken as exact).
The mount block is :attr:`RefinedHandEye.cov_mount` (rad, mm); it applies to the paper camera
frame as well, which differs from the OpenCV frame by a fixed rotation on the right.

Projection: OpenCV's pinhole with ``(k1, k2, p1, p2, k3)`` distortion, in numpy for all views at
once (tested equal to ``cv2.projectPoints``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytransform3d.transformations as pt
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from eyebench._checks import check_array, check_choice, check_scalar
from eyebench._errors import DegenerateGeometryError
from eyebench.handeye import consistency as cons
from eyebench.handeye.calibrate import (
    HandEyeEstimate,
    check_poses,
    cv_from_paper_pose,
    paper_from_cv_pose,
)

__all__ = ["LOSSES", "RefinedHandEye", "project_views", "refine_hand_eye", "refined_label"]

#: Losses of ``scipy.optimize.least_squares``.
LOSSES = ("linear", "soft_l1", "huber", "cauchy", "arctan")
#: Indices into ``(k1, k2, p1, p2, k3)`` refined per distortion model (as the calibration's).
FREE_DIST = {"none": (), "k1k2": (0, 1), "k1k2p1p2k3": (0, 1, 2, 3, 4)}
#: Largest condition number of ``J^T J`` for which the covariance is returned.
MAX_CONDITION = 1e14


def refined_label(start: str) -> str:
    """The table label of the refinement started from ``start``: ``REPROJ(<start>)``."""
    return f"REPROJ({start})"


def _project(K, dist, board2cam, points, view, block: int = 0):
    """OpenCV's projection of board points (N, 3), each seen in view ``view[n]``: (N, 2) px.

    ``block`` > 0 says that the views come in blocks of that many points in view order
    (``view = repeat(arange(V), block)``): each view's rotation then broadcasts over its block
    instead of being gathered per point, the same products at half the cost.
    """
    if block:
        P = points.reshape(-1, block, 3, 1)
        x = (board2cam[:, None, :3, :3] @ P)[..., 0] + board2cam[:, None, :3, 3]
        return _distort(K, dist, x.reshape(-1, 3))
    R, t = board2cam[view, :3, :3], board2cam[view, :3, 3]
    x = (R @ points[..., None])[..., 0] + t
    return _distort(K, dist, x)


def _distort(K, dist, x):
    a, b = x[..., 0] / x[..., 2], x[..., 1] / x[..., 2]
    k1, k2, p1, p2, k3 = dist
    r2 = a * a + b * b
    radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3))
    xd = a * radial + 2.0 * p1 * a * b + p2 * (r2 + 2.0 * a * a)
    yd = b * radial + p1 * (r2 + 2.0 * b * b) + 2.0 * p2 * a * b
    u = K[0, 0] * xd + K[0, 2]  # OpenCV's model has no skew: K[0, 1] is ignored, as there
    v = K[1, 1] * yd + K[1, 2]
    return np.stack([u, v], axis=-1)


def project_views(K: np.ndarray, dist: np.ndarray, board2cam: np.ndarray, corners: np.ndarray):
    """OpenCV's projection of the corners in every view, vectorised.

    Parameters
    ----------
    K : ndarray, shape (3, 3), px
        ``fx, fy, cx, cy`` are used (OpenCV's model has no skew).
    dist : ndarray, shape (5,)
        ``(k1, k2, p1, p2, k3)``.
    board2cam : ndarray, shape (V, 4, 4), mm
        Board pose in the OpenCV camera frame per view.
    corners : ndarray, shape (M, 3), mm
        Corners in the board frame.

    Returns
    -------
    ndarray, shape (V, M, 2), px
    """
    x = corners @ np.swapaxes(board2cam[:, :3, :3], -1, -2) + board2cam[:, None, :3, 3]
    return _distort(K, dist, x)


@dataclass(frozen=True, eq=False)
class RefinedHandEye:
    """Result of :func:`refine_hand_eye`.

    Attributes
    ----------
    method : str
        ``REPROJ(<start>)``.
    start : str
        The closed-form method it started from.
    cam2flange : ndarray, shape (4, 4), mm
        Refined mount of the **paper** camera frame.
    board2base : ndarray, shape (4, 4), mm
        Refined board pose in base.
    K : ndarray, shape (3, 3), px
    dist : ndarray, shape (5,)
        The intrinsics used (refined with ``intrinsics=True``, else as given).
    rms : float, px
        RMS reprojection error at the solution (sqrt of the mean squared Euclidean error).
    rms_start : float, px
        The same at the start.
    sigma_px : float, px
        Residual standard deviation per coordinate, ``sqrt(sum r^2 / (n - p))``.
    cov : ndarray, shape (p, p)
        Covariance of the parameters :attr:`names` (module docstring).
    names : tuple of str
        ``w_X1..3`` (rad), ``t_X1..3`` (mm), ``w_Z1..3``, ``t_Z1..3``, then ``fx, fy, cx, cy``
        and the distortion terms when refined.
    nfev : int
        Residual evaluations of the solver.
    """

    method: str
    start: str
    cam2flange: np.ndarray
    board2base: np.ndarray
    K: np.ndarray
    dist: np.ndarray
    rms: float
    rms_start: float
    sigma_px: float
    cov: np.ndarray
    names: tuple
    nfev: int

    @property
    def cov_mount(self) -> np.ndarray:
        """(6, 6) covariance of the mount's left perturbation (rotation vector rad, then mm)."""
        return self.cov[:6, :6]

    @property
    def std_mount(self) -> tuple[float, float]:
        """RMS standard deviation of the mount's rotation (rad) and translation (mm) axes."""
        d = np.sqrt(np.clip(np.diag(self.cov_mount), 0.0, None))
        return float(np.sqrt(np.mean(d[:3] ** 2))), float(np.sqrt(np.mean(d[3:] ** 2)))


def _perturbed(T0: np.ndarray, w: np.ndarray, dt: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = Rotation.from_rotvec(w).as_matrix() @ T0[:3, :3]
    T[:3, 3] = T0[:3, 3] + dt
    return T


class _Problem:
    """The residual function of the refinement around a centre (X0, Z0, K0, dist0)."""

    def __init__(self, G, views, X0, Z0, K0, dist0, free_dist, intrinsics):
        self.G_inv = np.linalg.inv(G)
        self.points, self.uv, self.view = views
        V, N = G.shape[0], self.view.shape[0]
        block = N // V if V and N % V == 0 else 0
        regular = block and np.array_equal(self.view, np.repeat(np.arange(V), block))
        self.block = block if regular else 0
        self.X0, self.Z0, self.K0, self.dist0 = X0, Z0, K0, dist0
        self.free_dist, self.intrinsics = list(free_dist), intrinsics
        self.n_params = 12 + (4 + len(self.free_dist) if intrinsics else 0)
        self._poses: dict = {}

    def _pose(self, T0, p):
        """``(T, inv(T) for the mount, else None)`` of ``_perturbed(T0, p[:3], p[3:])``, cached:
        a finite-difference step moves the mount or the board, so half of the solver's calls
        repeat the other pose."""
        mount = T0 is self.X0
        key = (mount, p.tobytes())
        if key not in self._poses:
            if len(self._poses) >= 64:
                self._poses.clear()
            T = _perturbed(T0, p[:3], p[3:])
            T.setflags(write=False)
            self._poses[key] = T, np.linalg.inv(T) if mount else None
        return self._poses[key]

    def _intrinsics(self, p):
        K, dist = self.K0.copy(), self.dist0.copy()
        if self.intrinsics:
            K[0, 0] += p[12]
            K[1, 1] += p[13]
            K[0, 2] += p[14]
            K[1, 2] += p[15]
            dist[self.free_dist] += p[16:]
        return K, dist

    def unpack(self, p):
        X = self._pose(self.X0, p[0:6])[0].copy()
        Z = self._pose(self.Z0, p[6:12])[0].copy()
        return (X, Z, *self._intrinsics(p))

    def residuals(self, p):
        _, X_inv = self._pose(self.X0, p[0:6])
        Z, _ = self._pose(self.Z0, p[6:12])
        K, dist = self._intrinsics(p)
        board2cam = X_inv @ self.G_inv @ Z
        return (_project(K, dist, board2cam, self.points, self.view, self.block) - self.uv).ravel()

    def jacobian(self, p):
        """Central differences; steps of 1e-6 rad, 1e-4 mm, 1e-4 px, 1e-7 (distortion)."""
        steps = np.r_[np.full(3, 1e-6), np.full(3, 1e-4), np.full(3, 1e-6), np.full(3, 1e-4)]
        if self.intrinsics:
            steps = np.r_[steps, np.full(4, 1e-4), np.full(len(self.free_dist), 1e-7)]
        J = np.empty((self.uv.size, self.n_params))  # (2N, p)
        for k, h in enumerate(steps):
            e = np.zeros(self.n_params)
            e[k] = h
            J[:, k] = (self.residuals(p + e) - self.residuals(p - e)) / (2.0 * h)
        return J


def _views(corners, uv_views, V: int):
    """Board points (N, 3), pixels (N, 2) and view indices (N,) of all views, checked."""
    per_view = isinstance(corners, list | tuple) and len(corners) > 0 and np.ndim(corners[0]) == 2
    if not per_view:
        c = check_array(corners, "corners", (-1, 3))
        uv = check_array(uv_views, "uv_views", (V, c.shape[0], 2))
        return np.tile(c, (V, 1)), uv.reshape(-1, 2), np.repeat(np.arange(V), c.shape[0])
    if len(corners) != V or len(uv_views) != V:
        raise ValueError(
            f"corners and uv_views: expected {V} views each, got {len(corners)} and {len(uv_views)}"
        )
    pts, uvs, idx = [], [], []
    for v, (c, u) in enumerate(zip(corners, uv_views, strict=True)):
        c = check_array(c, f"corners[{v}]", (-1, 3))
        uvs.append(check_array(u, f"uv_views[{v}]", (c.shape[0], 2)))
        pts.append(c)
        idx.append(np.full(c.shape[0], v))
    return np.concatenate(pts), np.concatenate(uvs), np.concatenate(idx)


def refine_hand_eye(
    flange2base,
    corners,
    uv_views,
    K,
    dist,
    start: HandEyeEstimate,
    board2cam_cv=None,
    *,
    intrinsics: bool = False,
    distortion: str = "k1k2",
    loss: str = "linear",
    f_scale: float = 1.0,
) -> RefinedHandEye:
    """Refine a hand-eye result on the reprojection error of the board corners.

    Parameters
    ----------
    flange2base : array-like, shape (V, 4, 4), mm
        Reported robot poses.
    corners : array-like, shape (M, 3), mm, or a sequence of V arrays (M_v, 3)
        Board corners in the board frame: the same in every view, or per view (views that see
        a subset, as detected on real images).
    uv_views : array-like, shape (V, M, 2), px, or a sequence of V arrays (M_v, 2)
        Their observed pixels per view.
    K : array-like, shape (3, 3), px
        Camera matrix of the intrinsic calibration.
    dist : array-like, shape (5,)
        ``(k1, k2, p1, p2, k3)``.
    start : HandEyeEstimate
        The closed-form result to start from (its ``board2base`` if it has one).
    board2cam_cv : array-like, shape (V, 4, 4), mm, or None
        The calibration's board poses; needed when ``start`` has no board pose.
    intrinsics : bool
        Also refine ``fx, fy, cx, cy`` and the distortion terms of ``distortion``.
    distortion : "none" | "k1k2" | "k1k2p1p2k3"
    loss : str
        One of :data:`LOSSES` (``scipy.optimize.least_squares``).
    f_scale : float, px
        Soft margin between inliers and outliers of a robust loss, > 0.

    Returns
    -------
    RefinedHandEye

    Raises
    ------
    ValueError
        Bad shapes, counts or options; a start without a board pose and no ``board2cam_cv``.
    DegenerateGeometryError
        ``J^T J`` singular at the solution (condition above :data:`MAX_CONDITION`): the views
        do not determine the parameters.
    RuntimeError
        The solver failed or returned non-finite parameters.
    """
    G = check_poses(flange2base, "flange2base")
    V = G.shape[0]
    views = _views(corners, uv_views, V)
    K = check_array(K, "K", (3, 3))
    dist = check_array(np.ravel(dist), "dist", (5,))
    check_choice(distortion, "distortion", tuple(FREE_DIST))
    check_choice(loss, "loss", LOSSES)
    f_scale = check_scalar(f_scale, "f_scale", positive=True)
    if not isinstance(start, HandEyeEstimate):
        raise ValueError(f"start: expected a HandEyeEstimate, got {type(start).__name__}")
    if V < 3:
        raise ValueError(f"flange2base: the refinement needs at least 3 views, got {V}")
    X0 = cv_from_paper_pose(start.cam2flange)
    if start.board2base is not None:
        Z0 = check_array(start.board2base, "start.board2base", (4, 4))
    elif board2cam_cv is not None:
        B = check_poses(board2cam_cv, "board2cam_cv", V)
        Z0 = cons.view_costs(G, B, X0)[2]
    else:
        raise ValueError(
            f"start: {start.method} has no board pose; pass board2cam_cv to estimate it"
        )
    prob = _Problem(G, views, X0, Z0, K, dist, FREE_DIST[distortion], intrinsics)
    r0 = prob.residuals(np.zeros(prob.n_params))
    method = "lm" if loss == "linear" else "trf"
    try:
        sol = least_squares(
            prob.residuals,
            np.zeros(prob.n_params),
            method=method,
            loss=loss,
            f_scale=f_scale,
            x_scale="jac",
            xtol=1e-12,
            ftol=1e-12,
            gtol=1e-12,
            max_nfev=200 * prob.n_params,
        )
    except (ValueError, np.linalg.LinAlgError) as exc:
        raise RuntimeError(f"{refined_label(start.method)}: the solver failed: {exc}") from exc
    if sol.status <= 0 or not np.all(np.isfinite(sol.x)):
        raise RuntimeError(
            f"{refined_label(start.method)}: the solver did not converge ({sol.message})"
        )
    X, Z, K1, dist1 = prob.unpack(sol.x)
    # re-centre on the solution so that the covariance is that of perturbations of it
    centred = _Problem(G, views, X, Z, K1, dist1, FREE_DIST[distortion], intrinsics)
    p0 = np.zeros(prob.n_params)
    r = centred.residuals(p0)
    J = centred.jacobian(p0)
    JtJ = J.T @ J
    with np.errstate(all="ignore"):
        cond = np.linalg.cond(JtJ)
    if not cond <= MAX_CONDITION:
        raise DegenerateGeometryError(
            f"{refined_label(start.method)}: the views do not determine the mount and board "
            f"pose (J^T J condition {cond:.3g})"
        )
    dof = max(r.size - prob.n_params, 1)
    s2 = float(r @ r) / dof
    cov = s2 * np.linalg.inv(JtJ)
    names = ("w_X1", "w_X2", "w_X3", "t_X1", "t_X2", "t_X3")
    names += ("w_Z1", "w_Z2", "w_Z3", "t_Z1", "t_Z2", "t_Z3")
    if intrinsics:
        terms = ("k1", "k2", "p1", "p2", "k3")
        names += ("fx", "fy", "cx", "cy", *(terms[i] for i in FREE_DIST[distortion]))
    n_pts = views[0].shape[0]
    return RefinedHandEye(
        method=refined_label(start.method),
        start=start.method,
        cam2flange=paper_from_cv_pose(X),
        board2base=pt.transform_from(Z[:3, :3], Z[:3, 3]),
        K=K1,
        dist=dist1,
        rms=float(np.sqrt(r @ r / n_pts)),
        rms_start=float(np.sqrt(r0 @ r0 / n_pts)),
        sigma_px=float(np.sqrt(s2)),
        cov=cov,
        names=names,
        nfev=int(sol.nfev),
    )
