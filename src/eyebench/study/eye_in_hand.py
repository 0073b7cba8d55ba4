"""Eye-in-hand study: the paper's back-projection with one known coordinate (eqs. 2-1..2-8).

Scene (sweeps other than ``lens_distance_mm``): the PUMA 560 carries the hand camera
(:data:`eyebench.scenes.CAM2FLANGE_DEFAULT`, :data:`eyebench.scenes.HAND_INTRINSICS`) above a
table. :data:`N_POSES` robot poses (inverse kinematics for a camera 350-550 mm from a seam centre,
tilted 10-30 degrees from straight down, rolled by the condition's psi;
:func:`eyebench.scenes.setups.robot_pose`) are drawn from generators
seeded by the config's ``scene_seed`` and the pose index, so that every sweep point and chunk
sees the same poses (common random numbers: the sweep curves show the swept parameter, not
pose-to-pose variation); trial ``t`` (global index) uses pose ``t mod N_POSES`` and draws a
planar seam of ``n_points`` points at a known height (:func:`eyebench.scenes.eye_in_hand_scene`)
and a spatial seam around it (:func:`eyebench.scenes.seam_spatial`, each point's z known). The
robot's joint angles are known up to ``joint_sigma_deg`` (the camera pose used by the methods
is the forward kinematics of the noisy joints), the known coordinate up to ``known_error_mm``;
the pixels carry unmodelled radial distortion ``k1`` and Gaussian noise ``sigma_px``.

Scene of the ``lens_distance_mm`` sweep: a free camera (no robot: the PUMA cannot put its hand
camera at its own base origin) whose lens lies at distance ``x`` from the base origin along
:data:`eyebench.scenes.setups.LENS_DIRECTION`, looking down at a seam 450 mm away along a fixed
axis, so that only the offset of the base origin changes. The paper's printed line ``lambda (x0,
y0, z0)`` passes through the base origin, so printed and corrected agree iff the lens is at the
origin.

Methods (``method/variant``): ``paper/printed`` (eqs. 2-2..2-8 as printed), ``paper/corrected``
(the ray from the lens), ``paper/corrected_psi0`` (corrected ray but the psi = 0 matrix of eq.
2-1), ``opencv`` (cv2.undistortPoints with the true distortion, ray from the OpenCV pose,
:func:`eyebench.baselines.backproject_opencv`) and ``crlb`` (the pixel-noise bound
:func:`eyebench.bounds.crlb_backprojection`). Metrics: ``err3d_mm`` (planar seam) and
``err3d_spatial_mm`` (spatial seam): per trial, the RMS over the seam of the 3D error, mm.

Scenes are drawn trial by trial in Python (about 1 ms each); the methods run vectorised over all
the trials that share a camera.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np

from eyebench import baselines, bounds, paper, scenes
from eyebench.scenes.setups import free_camera, free_seam, robot_pose, spatial_seam
from eyebench.study._common import (
    Rows,
    condition,
    deg,
    first_trial,
    selected_methods,
    trial_reasons,
    trial_rms,
)
from eyebench.variants import SWEPT, VARIANTS

if TYPE_CHECKING:
    import pandas as pd

#: Robot poses shared by all jobs of the study.
N_POSES = 8
#: The paper's variants, run as ``paper/<variant>``; ``opencv`` is run as the method ``opencv``.
PAPER_VARIANTS = tuple(v for v in SWEPT if VARIANTS[v].formula != "opencv")
#: What ``methods`` in the config may select: ``method/variant`` of the paper's variants, the
#: OpenCV route and the bound.
METHOD_LABELS = (*(f"paper/{v}" for v in PAPER_VARIANTS), "opencv", "crlb")
METRICS = ("err3d_mm", "err3d_spatial_mm")


def measure(
    cam: paper.PaperCamera, X: np.ndarray, k1: float, sigma: float, rng: np.random.Generator
) -> np.ndarray:
    """Measured pixels of base points: exact, then radially distorted, then noisy."""
    uv = scenes.true_pixels(cam, X)
    if k1 != 0.0:
        uv = scenes.distort_radial(cam, uv, k1)
    return scenes.add_pixel_noise(uv, sigma, rng)


def estimate(
    cam_est: paper.PaperCamera,
    uv: np.ndarray,
    z: np.ndarray,
    k1: float,
    run: frozenset[str] = frozenset(METHOD_LABELS),
) -> dict[tuple[str, str], np.ndarray]:
    """The estimate of the seam by each method of ``run``, shape (N, 3) each, NaN where failed."""
    return {key: estimate_one(cam_est, uv, z, k1, *key)[0] for key in method_keys(run)}


def method_keys(run: frozenset[str]) -> list[tuple[str, str]]:
    """``(method, variant)`` of the selected labels, in table order."""
    keys = [("paper", v) for v in PAPER_VARIANTS if f"paper/{v}" in run]
    return keys + ([("opencv", "")] if "opencv" in run else [])


def estimate_one(
    cam_est: paper.PaperCamera,
    uv: np.ndarray,
    z: np.ndarray,
    k1: float,
    method: str,
    variant: str,
    errors: str = "mask",
):
    """One method's estimate of the seam: ``(points, ok)`` with ``errors="mask"``; with
    ``errors="raise"`` the points, or the method's ``DegenerateGeometryError`` naming the cause."""
    if method == "opencv":
        K, cam2base_cv = paper.opencv_from_paper(cam_est)
        dist = np.array([k1, 0.0, 0.0, 0.0, 0.0])
        return baselines.backproject_opencv(K, dist, cam2base_cv, uv, "z", z, errors=errors)
    return paper.backproject(cam_est, uv, "z", z, errors=errors, **VARIANTS[variant].paper_kwargs)


def crlb_rms(cam: paper.PaperCamera, X: np.ndarray, sigma: float, n: int) -> np.ndarray:
    """Per-trial RMS of ``sqrt(trace CRLB)`` over groups of ``n`` points, mm; NaN if undefined."""
    if sigma == 0.0:
        return np.zeros(X.shape[0] // n)
    cov, ok = bounds.crlb_backprojection(paper.projection_matrix(cam), X, "z", sigma, errors="mask")
    value, _ = trial_rms(np.sqrt(np.trace(cov, axis1=1, axis2=2)).reshape(-1, n), ok.reshape(-1, n))
    return value


def run_rows(
    config: Mapping, sweep: str, x: float, chunk: int, n_trials: int, rng: np.random.Generator
) -> Rows:
    """Run ``n_trials`` eye-in-hand trials at one sweep point (the study contract).

    Scenes are drawn trial by trial; the methods then run once per camera (all trials of one
    robot pose together), or once per trial when joint noise gives every trial its own camera.
    """
    cond = condition(config, sweep, x)
    n = int(config["n_points"])
    psi, sigma, k1 = deg(cond["psi_deg"]), float(cond["sigma_px"]), float(cond["k1"])
    joint_sigma, known_sigma = deg(cond["joint_sigma_deg"]), float(cond["known_error_mm"])
    free = sweep == "lens_distance_mm"
    first = first_trial(config, chunk)
    if free:
        cam_free = free_camera(float(cond["lens_distance_mm"]), psi)
    else:
        seed = int(config["scene_seed"])
        poses = [robot_pose(np.random.default_rng([seed, k]), psi) for k in range(N_POSES)]

    # draw the scenes: (group key, true camera, camera the methods use, planar, spatial)
    groups: dict[object, list[int]] = {}
    cams: dict[object, tuple[paper.PaperCamera, paper.PaperCamera]] = {}
    seams = {metric: np.empty((n_trials, n, 3)) for metric in METRICS}
    for t in range(n_trials):
        if free:
            key, cam, cam_est = "free", cam_free, cam_free
            planar = free_seam(rng, cam, n)
        else:
            k = (first + t) % N_POSES
            scene = scenes.eye_in_hand_scene(rng, n=n, q=poses[k])
            cam, planar = scene.camera, np.asarray(scene.points)
            key, cam_est = k, cam
            if joint_sigma > 0.0:
                key = ("trial", t)
                cam_est = scenes.hand_camera(
                    scenes.PUMA560, scenes.joint_noise(poses[k], joint_sigma, rng)
                )
        groups.setdefault(key, []).append(t)
        cams[key] = (cam, cam_est)
        seams["err3d_mm"][t] = planar
        seams["err3d_spatial_mm"][t] = spatial_seam(rng, cam, planar, n)

    run = selected_methods(config, METHOD_LABELS)
    keys = method_keys(run)
    err = {(k, metric): np.full((n_trials, n), np.nan) for k in keys for metric in METRICS}
    bound = {metric: np.full(n_trials, np.nan) for metric in METRICS}
    inputs: dict[tuple[str, int], tuple] = {}  # (metric, trial) -> what its methods were given
    for key, ts in groups.items():
        cam, cam_est = cams[key]
        for metric in METRICS:
            X = seams[metric][ts].reshape(-1, 3)
            uv = measure(cam, X, k1, sigma, rng)
            z = scenes.perturb(X[:, 2], known_sigma, rng)
            for i, t in enumerate(ts):
                part = slice(i * n, (i + 1) * n)
                inputs[metric, t] = (cam_est, uv[part], z[part])
            for mk, Xh in estimate(cam_est, uv, z, k1, run).items():
                err[mk, metric][ts] = np.linalg.norm(Xh - X, axis=1).reshape(len(ts), n)
            if "crlb" in run:
                bound[metric][ts] = crlb_rms(cam, X, sigma, n)

    rows = Rows("eye_in_hand", sweep, x, chunk, first)
    for (method, variant), metric in err:
        value, failed = trial_rms(err[(method, variant), metric])

        def rerun(t, method=method, variant=variant, metric=metric):
            estimate_one(*inputs[metric, t], k1, method, variant, errors="raise")

        default = f"{method}/{variant}: degenerate point (ray parallel to or behind the plane)"
        rows.add(method, variant, metric, value, failed, trial_reasons(failed, rerun, default))
    for metric in METRICS if "crlb" in run else ():
        rows.add("crlb", "", metric, bound[metric], None, "crlb: ray parallel to the plane")
    return rows


def run_chunk(
    config: Mapping, sweep: str, x: float, chunk: int, n_trials: int, rng: np.random.Generator
) -> pd.DataFrame:
    """:func:`run_rows` as a tidy frame (the study contract, :mod:`eyebench.study.registry`)."""
    return run_rows(config, sweep, x, chunk, n_trials, rng).frame()
