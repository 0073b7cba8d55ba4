"""A multi-joint arm with a hand camera: standard DH kinematics of the PUMA 560.

Frames: ``flange2base = fk(q)`` is the pose of the last DH frame (the flange, z along the
tool axis) in the robot base frame, whose origin is on the shoulder (joint 2) axis, z up.
The hand camera is rigidly mounted on the flange: ``cam2base = flange2base @ cam2flange``,
with the paper camera frame of docs/conventions.md (optical axis +Y).

Standard (distal) Denavit-Hartenberg convention: link ``i`` contributes
``A_i = Rz(theta_i + offset_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``, and
``flange2base = A_1 A_2 ... A_n``. All joints are revolute. Lengths in mm, angles in rad.
"""

from __future__ import annotations

import numpy as np
import pytransform3d.batch_rotations as pbr
import pytransform3d.rotations as pr
import pytransform3d.transformations as pt
from numpy.typing import ArrayLike
from scipy.optimize import leastsq

from eyebench._checks import check_array, check_scalar
from eyebench._rotation import rotation_from_matrix
from eyebench.paper import PaperCamera
from eyebench.scenes._validate import check_count, check_transform
from eyebench.scenes.cameras import HAND_INTRINSICS, Intrinsics, camera_from_pose

__all__ = [
    "CAM2FLANGE_DEFAULT",
    "PUMA560",
    "PUMA560_QN",
    "DHRobot",
    "hand_camera",
    "place_hand_camera",
]

# Rotation-residual weight in IK: turns rad into mm so that position and orientation
# errors carry comparable weight for a 100 mm lever.
_IK_LENGTH = 100.0

# Deterministic restart directions for IK (no random generator inside a solver): each
# row is a sign pattern over the six joints, scaled by the restart step.
_RESTART_SIGNS = np.array(
    [
        [1, 1, 1, 1, 1, 1],
        [-1, -1, -1, -1, -1, -1],
        [1, -1, 1, -1, 1, -1],
        [-1, 1, -1, 1, -1, 1],
        [1, 1, -1, -1, 1, 1],
        [-1, -1, 1, 1, -1, -1],
        [1, -1, -1, 1, -1, 1],
        [-1, 1, 1, -1, 1, -1],
    ],
    dtype=float,
)

# Constants of the Jacobian, read-only: the identity, and the generator of rotation about z.
_EYE4 = np.eye(4)
_EYE4.setflags(write=False)
_DZ = np.zeros((4, 4))
_DZ[0, 1], _DZ[1, 0] = -1.0, 1.0
_DZ.setflags(write=False)


class DHRobot:
    """A serial arm of revolute joints in standard Denavit-Hartenberg form.

    Parameters
    ----------
    dh : array-like, shape (n, 4)
        One row per link: ``(a, alpha, d, offset)`` in (mm, rad, mm, rad); joint ``i``
        turns ``theta_i = q_i + offset_i`` about ``z_{i-1}``.
    qlim : array-like, shape (n, 2), rad, optional
        Joint limits ``(min, max)``; only used by :meth:`within_limits`.
    name : str

    Attributes
    ----------
    dh : ndarray, shape (n, 4), read-only
    qlim : ndarray, shape (n, 2), read-only, or None
    n : int
        Number of joints.
    """

    def __init__(self, dh: ArrayLike, qlim: ArrayLike | None = None, name: str = "robot") -> None:
        dh = check_array(dh, "dh", (-1, 4), min_rows=1)
        dh.setflags(write=False)
        self.dh = dh
        self.n = dh.shape[0]
        if qlim is not None:
            qlim = check_array(qlim, "qlim", (self.n, 2))
            if np.any(qlim[:, 0] >= qlim[:, 1]):
                raise ValueError("qlim: every row must be (min, max) with min < max")
            qlim.setflags(write=False)
        self.qlim = qlim
        self.name = str(name)
        # Tz(d) Tx(a) Rx(alpha) does not depend on q: precompute it per link.
        self._fixed = np.stack(
            [
                pt.transform_from(pr.active_matrix_from_angle(0, alpha), [a, 0.0, d])
                for a, alpha, d, _ in dh
            ]
        )

    def __repr__(self) -> str:
        return f"DHRobot(name={self.name!r}, n={self.n})"

    def _check_q(self, q, name: str = "q") -> np.ndarray:
        return check_array(q, name, (self.n,), batch=True)

    def link_transforms(self, q: ArrayLike) -> np.ndarray:
        """The link matrices ``A_i``, shape (..., n, 4, 4), of joint angles (..., n) in rad."""
        return self._link_transforms(self._check_q(q))

    def _link_transforms(self, q: np.ndarray) -> np.ndarray:
        # q already checked (float64, shape (..., n)): the IK's inner loop skips the check
        theta = q + self.dh[:, 3]
        Rz = pbr.active_matrices_from_angles(2, theta.reshape(-1)).reshape(theta.shape + (3, 3))
        Rz_h = np.zeros(theta.shape + (4, 4))
        Rz_h[..., :3, :3] = Rz
        Rz_h[..., 3, 3] = 1.0
        return Rz_h @ self._fixed

    def fk(self, q: ArrayLike) -> np.ndarray:
        """Forward kinematics ``flange2base = A_1 ... A_n``.

        Parameters
        ----------
        q : array-like, shape (..., n), rad
            Joint angles; any leading batch axes.

        Returns
        -------
        flange2base : ndarray, shape (..., 4, 4), mm
        """
        return self._fk(self._check_q(q))

    def _fk(self, q: np.ndarray) -> np.ndarray:
        return self._product(self._link_transforms(q))

    def _product(self, A: np.ndarray) -> np.ndarray:
        T = A[..., 0, :, :]
        for i in range(1, self.n):
            T = T @ A[..., i, :, :]
        return T

    def _fk_and_jacobian(
        self, q: np.ndarray, A: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        # dA_i/dtheta_i = Q A_i with Q the generator of rotation about z, so
        # dT/dq_i = (A_1..A_{i-1}) Q (A_i..A_n): an exact Jacobian of every matrix entry.
        # A: the link matrices of q when the caller has them.
        if A is None:
            A = self._link_transforms(q)
        Q = _DZ
        prefix = [_EYE4]
        for i in range(self.n):
            prefix.append(prefix[-1] @ A[i])
        suffix = [_EYE4]
        for i in reversed(range(self.n)):
            suffix.append(A[i] @ suffix[-1])
        suffix = suffix[::-1]  # suffix[i] = A_i ... A_n (0-based)
        dT = np.stack([prefix[i] @ Q @ suffix[i] for i in range(self.n)])
        return prefix[-1], dT

    def jacobian(self, q: ArrayLike) -> np.ndarray:
        """Geometric Jacobian of the flange in base, shape (6, n).

        Rows 0-2: velocity of the flange origin per joint rate (mm/rad); rows 3-5: angular
        velocity per joint rate (rad/rad), both in base coordinates.

        Parameters
        ----------
        q : array-like, shape (n,), rad
        """
        q = check_array(q, "q", (self.n,))
        T, dT = self._fk_and_jacobian(q)
        omega = dT[:, :3, :3] @ T[:3, :3].T  # skew-symmetric, one per joint
        return np.vstack(
            [dT[:, :3, 3].T, np.stack([omega[:, 2, 1], omega[:, 0, 2], omega[:, 1, 0]])]
        )

    def wrap_to_limits(self, q: ArrayLike) -> np.ndarray:
        """Shift each joint angle by a multiple of 2 pi into ``qlim`` where one fits.

        Parameters
        ----------
        q : array-like, shape (..., n), rad

        Returns
        -------
        q : ndarray, shape (..., n), rad
            Same pose (``fk`` unchanged); angles that fit no shift are left as given.
        """
        q = self._check_q(q)
        if self.qlim is None:
            return q
        lo, hi = self.qlim[:, 0], self.qlim[:, 1]
        # Smallest shift that lifts q above lo; it fits when it also stays below hi.
        shifted = q + 2.0 * np.pi * np.ceil((lo - q) / (2.0 * np.pi))
        return np.where(shifted <= hi, shifted, q)

    def within_limits(self, q: ArrayLike) -> np.ndarray:
        """Whether joint angles lie within ``qlim`` as given (no wrapping), shape (...,) bool.

        All True when the robot has no ``qlim``.
        """
        q = self._check_q(q)
        if self.qlim is None:
            return np.ones(q.shape[:-1], dtype=bool)
        return np.all((q >= self.qlim[:, 0]) & (q <= self.qlim[:, 1]), axis=-1)

    def ik(
        self,
        flange2base_target: ArrayLike,
        q0: ArrayLike,
        *,
        tol: float = 1e-9,
        restarts: int = 8,
        restart_step: float = 0.3,
        max_nfev: int = 200,
    ) -> np.ndarray:
        """Numerical inverse kinematics with MINPACK's Levenberg-Marquardt (``leastsq``).

        Minimises the position error (mm) and ``100 mm * (R(q) - R_target)`` with the exact
        Jacobian (Levenberg-Marquardt), first from ``q0``, then from ``restarts`` seeds
        ``q0 + restart_step * s`` for fixed sign patterns ``s``. The first start that meets
        the tolerance wins, so the solution is the one in the basin of ``q0`` (same arm,
        elbow and wrist configuration) whenever that converges. The result is wrapped to
        within pi of ``q0``. A solve takes about 1-3 ms.

        Parameters
        ----------
        flange2base_target : array-like, shape (4, 4), mm
            Requested flange pose (a rigid transform).
        q0 : array-like, shape (n,), rad
            Initial guess.
        tol : float
            Required residual: position error < ``tol`` mm and rotation error < ``tol`` rad.
        restarts : int
            Number of perturbed restarts after ``q0`` (at most 8).
        restart_step : float, rad
        max_nfev : int
            Function evaluations allowed per start.

        Returns
        -------
        q : ndarray, shape (n,), rad

        Raises
        ------
        RuntimeError
            If no start converges; the message names the smallest residual reached
            (e.g. for a target out of reach).
        """
        target = check_transform(flange2base_target, "flange2base_target")
        q0 = check_array(q0, "q0", (self.n,))
        tol = check_scalar(tol, "tol", positive=True)
        restart_step = check_scalar(restart_step, "restart_step")
        restarts = check_count(restarts, "restarts", 0, len(_RESTART_SIGNS))
        max_nfev = check_count(max_nfev, "max_nfev", 1)
        signs = np.resize(_RESTART_SIGNS, (len(_RESTART_SIGNS), self.n))[:restarts]
        seeds = [q0] + [q0 + restart_step * s for s in signs]
        p_t, R_t = target[:3, 3], target[:3, :3]

        # the solver asks for the Jacobian where it last evaluated the residual: the link
        # matrices of the last q serve both
        last: dict = {}

        def links(q):
            key = q.tobytes()
            if key not in last:
                last.clear()
                last[key] = self._link_transforms(q)
            return last[key]

        def residual(q):
            T = self._product(links(q))
            return np.concatenate([T[:3, 3] - p_t, _IK_LENGTH * (T[:3, :3] - R_t).ravel()])

        def jacobian(q):
            _, dT = self._fk_and_jacobian(q, links(q))
            return np.concatenate([dT[:, :3, 3].T, _IK_LENGTH * dT[:, :3, :3].reshape(self.n, 9).T])

        best = (np.inf, np.inf)
        for seed in seeds:
            # least_squares(method="lm") calls the same MINPACK lmder with these arguments;
            # leastsq does it without least_squares' wrappers (a fifth of an IK solve). Its
            # full output (no warning on a start that does not converge) comes with a
            # covariance, unused here, whose product may overflow on a hostile start.
            with np.errstate(all="ignore"):
                x = leastsq(
                    residual,
                    seed,
                    Dfun=jacobian,
                    full_output=True,
                    xtol=1e-15,
                    ftol=1e-15,
                    gtol=1e-15,
                    maxfev=max_nfev,
                )[0]
            T = self._fk(x)
            pos_err = float(np.linalg.norm(T[:3, 3] - p_t))
            rot_err = float(rotation_from_matrix(R_t.T @ T[:3, :3]).magnitude())
            if pos_err < tol and rot_err < tol:
                return q0 + (x - q0 + np.pi) % (2.0 * np.pi) - np.pi
            if max(pos_err, rot_err) < max(best):
                best = (pos_err, rot_err)
        raise RuntimeError(
            f"ik: no convergence from {len(seeds)} starts; smallest residual "
            f"{best[0]:.3g} mm position, {best[1]:.3g} rad rotation (tolerance {tol:g})"
        )


def _puma560() -> DHRobot:
    deg = np.pi / 180.0
    # Standard DH table of the Unimation PUMA 560 from Corke's Robotics Toolbox
    # (mdl_puma560, "params of 8/95"), after P. Corke and B. Armstrong-Helouvry, "A search
    # for consensus among model parameters reported for the PUMA 560 robot", Proc. IEEE
    # ICRA 1994, pp. 1608-1613: a2 = 431.8, a3 = 20.3, d3 = 150.05, d4 = 431.8 mm, base
    # frame on the shoulder (d1 = 0). Other published sets differ by up to 1.5 mm (e.g.
    # a3 = 20.32, d3 = 149.09, d4 = 433.07 mm); one consistent set is what matters here.
    # Joint limits from the same model (Wang & Chen, IEEE Trans. RA 7(4), 1991).
    dh = [
        # a (mm), alpha (rad), d (mm), offset (rad)
        [0.0, np.pi / 2, 0.0, 0.0],
        [431.8, 0.0, 0.0, 0.0],
        [20.3, -np.pi / 2, 150.05, 0.0],
        [0.0, np.pi / 2, 431.8, 0.0],
        [0.0, -np.pi / 2, 0.0, 0.0],
        [0.0, 0.0, 0.0, 0.0],
    ]
    qlim = np.array([[-160, 160], [-45, 225], [-225, 45], [-110, 170], [-100, 100], [-266, 266]])
    return DHRobot(dh, qlim * deg, name="PUMA 560")


#: The PUMA 560 in standard DH form (Corke & Armstrong-Helouvry 1994 via Corke's Robotics
#: Toolbox ``mdl_puma560``), mm and rad; base frame on the shoulder, z up. At ``q = 0`` the
#: flange is at (a2 + a3, -d3, d4) = (452.1, -150.05, 431.8) mm with the identity rotation.
PUMA560 = _puma560()

#: Corke's nominal non-singular configuration ``qn`` of the PUMA 560, rad: the arm reaches
#: forward with the tool axis pointing down, a good IK seed for looking at a table.
PUMA560_QN = np.array([0.0, np.pi / 4, np.pi, 0.0, np.pi / 4, 0.0])
PUMA560_QN.setflags(write=False)


def _cam2flange_default() -> np.ndarray:
    # The camera sits beside the welding torch: 60 mm off the tool axis (flange +y), 80 mm
    # out from the flange face, its optical axis along the tool axis (flange +z) tilted
    # 5 degrees towards it; camera X = flange x. Rx(90 deg) takes camera +Y to flange +z.
    R = pr.active_matrix_from_angle(0, np.deg2rad(95.0))
    T = pt.transform_from(R, [0.0, 60.0, 80.0])
    T.setflags(write=False)
    return T


#: Default hand-to-camera transform ``cam2flange`` (4, 4), mm: camera 60 mm off the tool
#: axis and 80 mm out from the flange, optical axis along the tool axis tilted 5 degrees
#: towards it.
CAM2FLANGE_DEFAULT = _cam2flange_default()


def hand_camera(
    robot: DHRobot,
    q: ArrayLike,
    cam2flange: ArrayLike = CAM2FLANGE_DEFAULT,
    intr: Intrinsics = HAND_INTRINSICS,
) -> PaperCamera:
    """The hand camera of ``robot`` at joint angles ``q``: ``cam2base = fk(q) @ cam2flange``.

    Parameters
    ----------
    robot : DHRobot
    q : array-like, shape (n,), rad
    cam2flange : array-like, shape (4, 4), mm
    intr : Intrinsics

    Returns
    -------
    PaperCamera
    """
    if not isinstance(robot, DHRobot):
        raise ValueError(f"robot: expected a DHRobot, got {type(robot).__name__}")
    q = check_array(q, "q", (robot.n,))
    cam2flange = check_transform(cam2flange, "cam2flange")
    # both transforms are checked rigid (fk builds one from rotations): skip pytransform3d's check
    return camera_from_pose(pt.concat(cam2flange, robot.fk(q), check=False), intr)


def place_hand_camera(
    robot: DHRobot,
    cam2base_target: ArrayLike,
    cam2flange: ArrayLike = CAM2FLANGE_DEFAULT,
    q0: ArrayLike = PUMA560_QN,
    **ik_options,
) -> np.ndarray:
    """Joint angles that put the hand camera at a requested pose (numerical IK).

    Parameters
    ----------
    robot : DHRobot
    cam2base_target : array-like, shape (4, 4), mm
        Requested camera pose, e.g. from :func:`eyebench.scenes.look_at`.
    cam2flange : array-like, shape (4, 4), mm
    q0 : array-like, shape (n,), rad
        IK seed (default: the PUMA 560 nominal pose ``qn``).
    **ik_options
        Passed to :meth:`DHRobot.ik` (``tol``, ``restarts``, ``restart_step``).

    Returns
    -------
    q : ndarray, shape (n,), rad
        ``fk(q) @ cam2flange`` equals ``cam2base_target`` to ``tol`` (1e-9 mm and rad).

    Raises
    ------
    RuntimeError
        If the pose is out of reach (from :meth:`DHRobot.ik`).
    """
    if not isinstance(robot, DHRobot):
        raise ValueError(f"robot: expected a DHRobot, got {type(robot).__name__}")
    cam2base_target = check_transform(cam2base_target, "cam2base_target")
    cam2flange = check_transform(cam2flange, "cam2flange")
    # both checked by check_transform above: skip pytransform3d's own (slower) check
    flange2base = pt.concat(
        pt.invert_transform(cam2flange, check=False), cam2base_target, check=False
    )
    return robot.ik(flange2base, q0, **ik_options)
