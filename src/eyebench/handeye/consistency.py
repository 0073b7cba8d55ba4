"""Truth-free checks of hand-eye data and results: is the mount determined, does a result fit?

Both checks compare with what the measurement noise explains, and both estimate that noise from
the data themselves, so they need neither the true mount nor the noise levels.

Model. The board is fixed in base: ``G_i X B_i = Z`` for every view ``i``, with the robot pose
``G_i = flange2base``, the mount ``X = cam2flange``, the board pose in the camera
``B_i = board2cam`` and the board pose in base ``Z = board2base``. Per view, the residuals of a
mount and a board pose are the rotation ``e_R,i = log(R_Gi R_X R_Bi R_Z^T)`` (rotation vector,
rad) and the translation ``e_t,i = p_i - t_Z`` with ``p_i = R_Gi (R_X t_Bi + t_X) + t_Gi``, the
board origin in base seen through view i (mm). Each view carries its own noise, so the
residuals of different views are independent (the motions ``A X = X B`` between pairs of poses
would share the poses' noise and make any statistic overconfident by a factor growing with the
number of poses).

The least-squares fit (:func:`fit_views`): the rotations ``R_X``, ``R_Z`` minimising
``C_R = sum |e_R,i|^2`` (started from the quaternion form ``q_A q_X = q_X q_B`` of the
consecutive motions, refined with ``scipy.optimize.least_squares``), then ``t_X``, ``t_Z``
minimising ``C_t = sum |e_t,i|^2`` given ``R_X`` (linear least squares). Its residual variances
per component, ``s_R^2 = C_R / (3V - 6)`` and ``s_t^2 = C_t / (3V - 6)``, are the noise the data
show; they are floored at :data:`ROT_FLOOR` and :data:`TRANS_FLOOR` times the scale, so that
exact data are judged by their rounding, not by 0.

1. Determined beyond the noise (:func:`axis_spread`). The mount is determined when the rotation
   axes of the motions are not all parallel. Stack the rotation vectors ``theta_k a_k`` of the
   consecutive flange motions ``A_k = G_{k+1}^-1 G_k`` (K = V - 1, (K, 3)); their second
   singular value ``s_1`` measures the spread off the dominant axis (``s_1^2``: the summed
   squared component in the best-spread direction). Were all true axes parallel, the off-axis
   components would be noise alone: a motion carries the noise of two views, at most
   ``2 s_R^2`` per component (``s_R`` includes the camera's share, so this is an upper bound),
   hence ``E[s_1^2] <= 2 K (2 s_R^2)`` over the two off-axis components. The ratio
   ``s_1 / sqrt(K) / (2 s_R)`` is therefore about 1 or less for parallel axes, whatever the
   number of poses, and grows with the true spread over the noise; below
   :data:`NOISE_SPREAD_FACTOR` the axes are "parallel within the noise" and the mount's
   rotation about the dominant axis (and its translation along it) is not determined beyond
   what the noise allows.

2. Consistency of a result (:func:`consistency`). Given a mount X, the best board pose is
   explicit (``t_Z`` the mean of the ``p_i``, ``R_Z`` the rotation mean of ``R_Gi R_X R_Bi``),
   which gives its costs ``C_R(X)``, ``C_t(X)``. The excess over the fit,
   ``d^2 = (C_R(X) - C_R,min) / s_R^2 + (C_t(X) - C_t,min) / s_t^2``, is the squared
   Mahalanobis distance of X from the fit under the fit's own covariance (chi-square with 6
   degrees of freedom for an efficient estimate: ``d`` about 2.4). A result beyond
   :data:`MAX_MAHALANOBIS` fit standard deviations and beyond :data:`CONSENSUS_FACTOR` times
   the distance of the closest of the seven closed forms on the same data contradicts the data:
   :func:`eyebench.handeye.calibrate.check_result` refuses it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from eyebench._rotation import rotation_from_matrix

__all__ = [
    "CONSENSUS_FACTOR",
    "MAX_MAHALANOBIS",
    "NOISE_SPREAD_FACTOR",
    "AxisSpread",
    "Consistency",
    "ViewFit",
    "axis_spread",
    "consistency",
    "fit_views",
    "relative_motions",
    "view_costs",
]

#: Axis spread below this multiple of the spread that noise alone gives: parallel within noise.
NOISE_SPREAD_FACTOR = 3.0
#: Distance from the least-squares fit (in fit standard deviations) below which a result is
#: always accepted. An efficient estimate under the model's independent isotropic noise is at
#: about sqrt(6) = 2.4; board poses from a real calibration carry anisotropic, correlated noise
#: and a common bias from the intrinsics, so that TSAI, PARK and SHAH reach 10-15 in the
#: hand-eye study's trials.
MAX_MAHALANOBIS = 15.0
#: A result beyond :data:`MAX_MAHALANOBIS` is refused only when it is also more than this many
#: times as far as the closest of the seven methods' results on the same data. With precise
#: data every closed form is many fit deviations from the optimum (PARK 22 with exact joints
#: and 0.2 px noise); relative to the closest one, only outliers are refused. Measured over
#: 20 trials each of six conditions of the hand-eye study and 12 each of three wrist-only
#: scenes: TSAI, PARK, HORAUD and SHAH were never refused (at most 0.9 of the limit).
CONSENSUS_FACTOR = 4.0
#: Floor of the rotation residual's standard deviation, rad (rounding of exact data).
ROT_FLOOR = 1e-9
#: Floor of the translation residual's standard deviation, relative to the largest
#: translation of the poses (or 1 mm).
TRANS_FLOOR = 1e-9


def relative_motions(flange2base: np.ndarray, board2cam: np.ndarray):
    """Consecutive motions ``A_k = G_{k+1}^-1 G_k`` and ``B_k = B_{k+1} B_k^-1``.

    Parameters
    ----------
    flange2base : ndarray, shape (V, 4, 4), mm
    board2cam : ndarray, shape (V, 4, 4), mm
        Board pose in the camera frame of the mount (any camera frame, the same in all views).

    Returns
    -------
    A, B : ndarray, shape (V - 1, 4, 4)
        With ``A_k X = X B_k`` for ``X = cam2flange``.
    """
    G, B = np.asarray(flange2base, float), np.asarray(board2cam, float)
    return np.linalg.inv(G[1:]) @ G[:-1], B[1:] @ np.linalg.inv(B[:-1])


def _quaternions(R: np.ndarray) -> np.ndarray:
    """Unit quaternions (w, x, y, z), w >= 0, of rotation matrices (K, 3, 3)."""
    q = rotation_from_matrix(R).as_quat(scalar_first=True)
    return q * np.where(q[:, :1] < 0, -1.0, 1.0)


def _left(q: np.ndarray) -> np.ndarray:
    """(K, 4, 4) matrices with ``q * p = L(q) p`` (Hamilton product, scalar first)."""
    w, x, y, z = q.T
    rows = [[w, -x, -y, -z], [x, w, -z, y], [y, z, w, -x], [z, -y, x, w]]
    return np.stack([np.stack(r, -1) for r in rows], -2)


def _right(q: np.ndarray) -> np.ndarray:
    """(K, 4, 4) matrices with ``p * q = R(q) p``."""
    w, x, y, z = q.T
    rows = [[w, -x, -y, -z], [x, w, z, -y], [y, -z, w, x], [z, y, -x, w]]
    return np.stack([np.stack(r, -1) for r in rows], -2)


def _rotation_start(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """The rotation solving ``q_A q_X = q_X q_B`` in least squares (smallest singular vector)."""
    qa, qb = _quaternions(A[:, :3, :3]), _quaternions(B[:, :3, :3])
    M = (_left(qa) - _right(qb)).reshape(-1, 4)
    q = np.linalg.svd(M)[2][-1]
    return Rotation.from_quat(q, scalar_first=True).as_matrix()


def _through(G: np.ndarray, X: np.ndarray, B: np.ndarray):
    """Rotations (V, 3, 3) and board origins (V, 3) in base of ``G_i X B_i``."""
    R = G[:, :3, :3] @ X[:3, :3] @ B[:, :3, :3]
    cam = B[:, :3, 3] @ X[:3, :3].T + X[:3, 3]  # board origin in the flange frame, (V, 3)
    p = (G[:, :3, :3] @ cam[..., None])[..., 0] + G[:, :3, 3]
    return R, p


def _rotation_mean(R: np.ndarray, steps: int = 3) -> np.ndarray:
    """The rotation minimising ``sum |log(R_i M^T)|^2`` (Gauss-Newton from the chordal mean)."""
    U, _, Vt = np.linalg.svd(R.sum(axis=0))
    M = U @ np.diag([1.0, 1.0, np.linalg.det(U @ Vt)]) @ Vt
    for _ in range(steps):
        step = rotation_from_matrix(R @ M.T).as_rotvec().mean(axis=0)
        M = Rotation.from_rotvec(step).as_matrix() @ M
    return M


def view_costs(G: np.ndarray, B: np.ndarray, X: np.ndarray) -> tuple[float, float, np.ndarray]:
    """The costs ``C_R`` (rad^2), ``C_t`` (mm^2) of a mount with its best board pose.

    Parameters
    ----------
    G : ndarray, shape (V, 4, 4)
        ``flange2base``.
    B : ndarray, shape (V, 4, 4)
        ``board2cam`` in the camera frame of X.
    X : ndarray, shape (4, 4)
        ``cam2flange``.

    Returns
    -------
    cost_rot, cost_trans : float
    board2base : ndarray, shape (4, 4)
        The board pose ``Z`` that minimises them given X (rotation mean, mean translation).
    """
    G, B = np.asarray(G, float), np.asarray(B, float)
    R, p = _through(G, X, B)
    RZ = _rotation_mean(R)
    tZ = p.mean(axis=0)
    cost_rot = float(np.sum(rotation_from_matrix(R @ RZ.T).as_rotvec() ** 2))
    cost_trans = float(np.sum((p - tZ) ** 2))
    Z = np.eye(4)
    Z[:3, :3], Z[:3, 3] = RZ, tZ
    return cost_rot, cost_trans, Z


@dataclass(frozen=True)
class ViewFit:
    """The least-squares mount and board pose of ``G_i X B_i = Z``, and the noise they show.

    Attributes
    ----------
    X : ndarray, shape (4, 4)
        The fitted mount (in the camera frame of the board poses).
    Z : ndarray, shape (4, 4)
        The fitted board pose in base.
    cost_rot, cost_trans : float
        ``C_R`` (rad^2) and ``C_t`` (mm^2) at the fit.
    s_rot : float, rad
        Per-component standard deviation of the rotation residual (floored).
    s_trans : float, mm
        Per-component standard deviation of the translation residual (floored).
    n_views : int
    """

    X: np.ndarray
    Z: np.ndarray
    cost_rot: float
    cost_trans: float
    s_rot: float
    s_trans: float
    n_views: int


def fit_views(G: np.ndarray, B: np.ndarray) -> ViewFit:
    """Least-squares mount and board pose (module docstring), with the residual noise.

    The residuals are weighted alike in every direction (one standard deviation for the
    rotation, one for the translation). Per-axis weights in each camera's frame (board poses
    from a calibration are less certain in depth than sideways) were tried and made the
    statistic less reliable, not more: estimated from 10 views they are noisy, and they miss
    the correlation between a board pose's tilt and its lateral position, so that PARK's
    distances in the hand-eye study's trials grew from at most 14 to 41.

    Parameters
    ----------
    G : ndarray, shape (V, 4, 4), V >= 3
        ``flange2base``.
    B : ndarray, shape (V, 4, 4)
        ``board2cam``.

    Returns
    -------
    ViewFit
    """
    G, B = np.asarray(G, float), np.asarray(B, float)
    V = G.shape[0]
    RG, RB = G[:, :3, :3], B[:, :3, :3]
    RX0 = _rotation_start(*relative_motions(G, B))
    RZ0 = _rotation_mean(RG @ RX0 @ RB)

    # a finite-difference step moves the mount or the board: the other one's part repeats, so
    # both parts are kept per parameter vector (the same products as RG @ RX @ RB @ RZ.T)
    parts: dict = {}

    def part(key, build):
        if key not in parts:
            if len(parts) >= 64:
                parts.clear()
            parts[key] = build()
        return parts[key]

    def residuals(x):
        w_X, w_Z = x[:3], x[3:]
        GXB = part(
            (0, w_X.tobytes()), lambda: RG @ (Rotation.from_rotvec(w_X).as_matrix() @ RX0) @ RB
        )
        RZ_T = part((1, w_Z.tobytes()), lambda: (Rotation.from_rotvec(w_Z).as_matrix() @ RZ0).T)
        return rotation_from_matrix(GXB @ RZ_T).as_rotvec().ravel()

    sol = least_squares(residuals, np.zeros(6), method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15)
    RX = rotation_from_matrix(Rotation.from_rotvec(sol.x[:3]).as_matrix() @ RX0).as_matrix()
    # translation: R_Gi t_X - t_Z = -(R_Gi R_X t_Bi + t_Gi), linear in (t_X, t_Z)
    M = np.concatenate([RG, np.broadcast_to(-np.eye(3), (V, 3, 3))], axis=2).reshape(-1, 6)
    rhs = -(RG @ (B[:, :3, 3] @ RX.T)[..., None])[..., 0] - G[:, :3, 3]
    X = np.eye(4)
    X[:3, :3], X[:3, 3] = RX, np.linalg.lstsq(M, rhs.reshape(-1), rcond=None)[0][:3]
    cost_rot, cost_trans, Z = view_costs(G, B, X)
    dof = max(3 * V - 6, 1)
    scale = float(max(np.abs(G[:, :3, 3]).max(), np.abs(B[:, :3, 3]).max(), 1.0))
    s_rot = max(float(np.sqrt(cost_rot / dof)), ROT_FLOOR)
    s_trans = max(float(np.sqrt(cost_trans / dof)), TRANS_FLOOR * scale)
    return ViewFit(X, Z, cost_rot, cost_trans, s_rot, s_trans, V)


@dataclass(frozen=True)
class AxisSpread:
    """How far the motions' rotation axes spread, against what noise alone gives.

    Attributes
    ----------
    spread : float, rad
        ``s_1 / sqrt(K)``: RMS off-axis component of the consecutive flange motions' rotation
        vectors in the best-spread direction.
    noise : float, rad
        ``2 s_R``: the most that noise alone gives it (module docstring).
    ratio : float
        ``spread / noise``.
    """

    spread: float
    noise: float
    ratio: float


def axis_spread(G: np.ndarray, fit: ViewFit) -> AxisSpread:
    """The axis spread of the flange motions of ``G`` against the fit's noise."""
    A = np.linalg.inv(G[1:]) @ G[:-1]
    rotvec = rotation_from_matrix(A[:, :3, :3]).as_rotvec()
    s = np.linalg.svd(rotvec, compute_uv=False)
    spread = float(s[1] / np.sqrt(A.shape[0]))
    noise = float(2.0 * fit.s_rot)
    return AxisSpread(spread, noise, spread / noise)


@dataclass(frozen=True)
class Consistency:
    """How well a mount fits the views, against the least-squares fit.

    Attributes
    ----------
    mahalanobis : float
        ``sqrt(d^2)``, in standard deviations of the fit (module docstring).
    rms_rot : float, rad
        RMS over the views of ``|e_R,i|`` for the mount (with its best board pose).
    rms_trans : float, mm
        RMS over the views of ``|e_t,i|``.
    fit_rms_rot, fit_rms_trans : float
        The same for the fit.
    """

    mahalanobis: float
    rms_rot: float
    rms_trans: float
    fit_rms_rot: float
    fit_rms_trans: float


def consistency(G: np.ndarray, B: np.ndarray, X: np.ndarray, fit: ViewFit) -> Consistency:
    """The excess cost of a mount ``X`` over the fit, in the fit's standard deviations.

    Parameters
    ----------
    G, B : ndarray, shape (V, 4, 4)
        ``flange2base`` and ``board2cam`` (camera frame of X).
    X : ndarray, shape (4, 4)
        ``cam2flange``.
    fit : ViewFit
        :func:`fit_views` of the same views.

    Returns
    -------
    Consistency
    """
    c_rot, c_trans, _ = view_costs(G, B, X)
    # the fit minimises the rotation cost, then the translation cost given its rotation: a
    # mount may beat it on translation by what it loses on rotation, hence the clips at 0
    d2 = max(c_rot - fit.cost_rot, 0.0) / fit.s_rot**2
    d2 += max(c_trans - fit.cost_trans, 0.0) / fit.s_trans**2
    V = fit.n_views
    return Consistency(
        float(np.sqrt(d2)),
        float(np.sqrt(c_rot / V)),
        float(np.sqrt(c_trans / V)),
        float(np.sqrt(fit.cost_rot / V)),
        float(np.sqrt(fit.cost_trans / V)),
    )
