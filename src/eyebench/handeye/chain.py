"""The measurement of a seam with an eye-in-hand camera whose parameters were calibrated.

At a measurement pose the camera pose is the forward kinematics of the *reported* joints
times the *estimated* hand-to-camera transform, ``cam2base = flange2base @ cam2flange``; the
intrinsics are the *estimated* OpenCV camera matrix. Both are converted to the paper's
parameters (theta, phi, psi, lens, f, Ku, Kv, u0, v0) by
:func:`eyebench.paper.paper_camera_from_cam2base` with ``Ku = fx / f``, ``Kv = -fy / f``
(docs/conventions.md; only the products ``Ku f``, ``Kv f`` are observable, so ``f`` is the
nominal image distance). The seam pixels are then back-projected to the known height by one of
the variants of :data:`eyebench.variants.VARIANTS` (``opencv`` with the estimated distortion).
"""

from __future__ import annotations

from eyebench import baselines, paper
from eyebench._checks import check_choice, check_matrix, check_scalar
from eyebench.handeye.calibrate import cv_from_paper_pose
from eyebench.variants import VARIANTS

__all__ = ["VARIANTS", "estimated_camera", "locate_seam", "locate_seam_with"]


def estimated_camera(K, cam2flange, flange2base, f: float) -> paper.PaperCamera:
    """The paper camera built from estimated intrinsics, mount and robot pose.

    Parameters
    ----------
    K : array-like, shape (3, 3), px
        OpenCV camera matrix (zero skew).
    cam2flange : array-like, shape (4, 4), mm
        Mount of the paper camera frame on the flange.
    flange2base : array-like, shape (4, 4), mm
        Forward kinematics of the reported joints.
    f : float, mm
        Image distance used to split ``fx = Ku f``, ``fy = -Kv f``.

    Returns
    -------
    PaperCamera
    """
    K = check_matrix(K, "K", (3, 3))
    f = check_scalar(f, "f", positive=True)
    cam2base = check_matrix(flange2base, "flange2base", (4, 4)) @ check_matrix(
        cam2flange, "cam2flange", (4, 4)
    )
    return paper.paper_camera_from_cam2base(
        cam2base, f, K[0, 0] / f, -K[1, 1] / f, K[0, 2], K[1, 2]
    )


def locate_seam(K, dist, cam2flange, flange2base, uv, height, variant: str, f: float):
    """Seam points in base from their pixels and the known height, with estimated parameters.

    Parameters
    ----------
    K : array-like, shape (3, 3), px
    dist : array-like, shape (5,) or None
        OpenCV distortion; used by ``variant="opencv"`` only (the paper has no distortion).
    cam2flange, flange2base : array-like, shape (4, 4), mm
        Estimated mount (paper camera frame) and reported robot pose.
    uv : array-like, shape (N, 2), px
        Observed seam pixels.
    height : float or array-like, shape (N,), mm
        The known z of the seam points.
    variant : str
        A key of :data:`eyebench.variants.VARIANTS`.
    f : float, mm

    Returns
    -------
    points : ndarray, shape (N, 3), mm
        NaN where the point failed.
    ok : ndarray of bool, shape (N,)
    """
    check_choice(variant, "variant", VARIANTS)
    cam = estimated_camera(K, cam2flange, flange2base, f)
    return locate_seam_with(cam, K, dist, uv, height, variant)


def locate_seam_with(cam: paper.PaperCamera, K, dist, uv, height, variant: str):
    """:func:`locate_seam` with the camera already built by :func:`estimated_camera`.

    The variants of one measurement share its camera; building it once saves most of the
    cost of a seam measurement.

    Parameters
    ----------
    cam : PaperCamera
        ``estimated_camera(K, cam2flange, flange2base, f)``.
    K, dist, uv, height, variant
        As :func:`locate_seam`.

    Returns
    -------
    points : ndarray, shape (N, 3), mm
    ok : ndarray of bool, shape (N,)
    """
    check_choice(variant, "variant", VARIANTS)
    spec = VARIANTS[variant]
    if spec.formula == "opencv":
        cam2base_cv = cv_from_paper_pose(cam.cam2base)
        return baselines.backproject_opencv(K, dist, cam2base_cv, uv, "z", height, errors="mask")
    return paper.backproject(
        cam, uv, "z", height, spec.formula, psi_zero=spec.psi_zero, errors="mask"
    )
