"""Eye-in-hand study: the paper's back-projection with one known coordinate (eqs. 2-1..2-8).

Camera: the preset of :mod:`eyebench.scenes.presets` named by the config's ``camera``
(``kuka_hand`` by default: the 1928 x 1208, 50 degree, distorted camera of the real KUKA data;
``legacy_hand`` the first narrow synthetic one, with which every number is what it was).

Scene (sweeps other than ``lens_distance_mm``): the PUMA 560 carries the hand camera
(:data:`eyebench.scenes.CAM2FLANGE_DEFAULT`) above a table. :data:`N_POSES` robot poses (inverse
kinematics for a camera 350-550 mm from a seam centre, tilted 10-30 degrees from straight down,
rolled by the condition's psi; :func:`eyebench.scenes.setups.robot_pose`) are drawn from
generators seeded by the config's ``scene_seed`` and the pose index, so that every sweep point
and chunk sees the same poses (common random numbers: the sweep curves show the swept parameter,
not pose-to-pose variation); trial ``t`` (global index) uses pose ``t mod N_POSES`` and draws a
planar seam of ``n_points`` points at a known height (:func:`eyebench.scenes.eye_in_hand_scene`),
of size ``seam_size`` times the smaller side of the field of view, and a spatial seam around it
(:func:`eyebench.scenes.seam_spatial`, each point's z known). The robot's joint angles are known
up to ``joint_sigma_deg`` (the camera pose used by the methods is the forward kinematics of the
noisy joints), the known coordinate up to ``known_error_mm``; the pixels carry the lens
distortion of :func:`distortion` (unmodelled by the paper's formulas) and Gaussian noise
``sigma_px``.

Lens distortion (OpenCV's ``k1 k2 p1 p2 k3``): ``dist_scale`` times the preset camera's real
coefficients, with ``k1`` replaced by the condition's ``k1`` unless that is null (the nominal:
the camera's own ``k1``). So the nominal condition images through the real lens, the
``dist_scale`` sweep scales the whole real distortion (0: a pinhole camera) and the ``k1`` sweep
sets the radial term over the range of real lenses (about -0.3 to 0.1) with the other terms
real. The legacy cameras have no distortion of their own, so there ``k1`` alone distorts.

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
``err3d_spatial_mm`` (spatial seam): per trial, the RMS over the seam of the 3D error, mm; and
``scene//covered_radius``: how far the trial's measured seam pixels (planar and spatial) reach
from the principal point, as a fraction of the distance to the farthest image corner
(:func:`eyebench.scenes.presets.covered_radius`; 1 = a corner).

Scenes are drawn trial by trial in Python (about 1 ms each); the methods run vectorised over all
the trials that share a camera.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np

from eyebench import baselines, bounds, paper, scenes
from eyebench.scenes.presets import CameraPreset, camera_preset, covered_radius
from eyebench.scenes.setups import SEAM_SIZE, free_camera, free_seam, robot_pose, spatial_seam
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
#: The error metrics (one per seam kind); the tables also carry ``scene//covered_radius``.
METRICS = ("err3d_mm", "err3d_spatial_mm")
#: Pseudo-method of the rows that describe the scene rather than a method's error.
SCENE = "scene"


def distortion(preset: CameraPreset, cond) -> np.ndarray:
    """The lens distortion ``(k1, k2, p1, p2, k3)`` the pixels of a condition carry.

    ``dist_scale`` (default 1) times the preset's real coefficients, then ``k1`` replaced by
    the condition's ``k1`` unless that is missing or None.

    Parameters
    ----------
    preset : CameraPreset
    cond : mapping
        The condition (``k1``, ``dist_scale``).

    Returns
    -------
    ndarray, shape (5,)
    """
    scale = cond.get("dist_scale")
    dist = (1.0 if scale is None else float(scale)) * preset.dist_array
    if cond.get("k1") is not None:
        dist[0] = float(cond["k1"])
    return dist


def measure(
    cam: paper.PaperCamera,
    X: np.ndarray,
    dist: np.ndarray,
    sigma: float,
    rng: np.random.Generator,
) -> np.ndarray:
    """Measured pixels of base points: projected through the lens distortion, then noisy."""
    uv = scenes.true_pixels(cam, X, dist if np.any(dist) else None)
    return scenes.add_pixel_noise(uv, sigma, rng)


def estimate(
    cam_est: paper.PaperCamera,
    uv: np.ndarray,
    z: np.ndarray,
    dist: np.ndarray,
    run: frozenset[str] = frozenset(METHOD_LABELS),
) -> dict[tuple[str, str], np.ndarray]:
    """The estimate of the seam by each method of ``run``, shape (N, 3) each, NaN where failed."""
    return {key: estimate_one(cam_est, uv, z, dist, *key)[0] for key in method_keys(run)}


def method_keys(run: frozenset[str]) -> list[tuple[str, str]]:
    """``(method, variant)`` of the selected labels, in table order."""
    keys = [("paper", v) for v in PAPER_VARIANTS if f"paper/{v}" in run]
    return keys + ([("opencv", "")] if "opencv" in run else [])


def estimate_one(
    cam_est: paper.PaperCamera,
    uv: np.ndarray,
    z: np.ndarray,
    dist: np.ndarray,
    method: str,
    variant: str,
    errors: str = "mask",
):
    """One method's estimate of the seam: ``(points, ok)`` with ``errors="mask"``; with
    ``errors="raise"`` the points, or the method's ``DegenerateGeometryError`` naming the cause.

    ``opencv`` undistorts with the true distortion ``dist`` (shape (5,)); the paper's formulas
    have no distortion model."""
    if method == "opencv":
        K, cam2base_cv = paper.opencv_from_paper(cam_est)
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
    preset = camera_preset(config.get("camera", "kuka_hand"))
    intr = preset.intrinsics
    seam_size = tuple(config.get("seam_size", SEAM_SIZE))
    n = int(config["n_points"])
    psi, sigma, dist = deg(cond["psi_deg"]), float(cond["sigma_px"]), distortion(preset, cond)
    joint_sigma, known_sigma = deg(cond["joint_sigma_deg"]), float(cond["known_error_mm"])
    free = sweep == "lens_distance_mm"
    first = first_trial(config, chunk)
    if free:
        cam_free = free_camera(float(cond["lens_distance_mm"]), psi, intr)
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
            planar = free_seam(rng, cam, n, intr, seam_size)
        else:
            k = (first + t) % N_POSES
            scene = scenes.eye_in_hand_scene(rng, n=n, q=poses[k], intr=intr, seam_size=seam_size)
            cam, planar = scene.camera, np.asarray(scene.points)
            key, cam_est = k, cam
            if joint_sigma > 0.0:
                key = ("trial", t)
                cam_est = scenes.hand_camera(
                    scenes.PUMA560,
                    scenes.joint_noise(poses[k], joint_sigma, rng),
                    scenes.CAM2FLANGE_DEFAULT,
                    intr,
                )
        groups.setdefault(key, []).append(t)
        cams[key] = (cam, cam_est)
        seams["err3d_mm"][t] = planar
        seams["err3d_spatial_mm"][t] = spatial_seam(rng, cam, planar, n, intr)

    run = selected_methods(config, METHOD_LABELS)
    keys = method_keys(run)
    err = {(k, metric): np.full((n_trials, n), np.nan) for k in keys for metric in METRICS}
    bound = {metric: np.full(n_trials, np.nan) for metric in METRICS}
    reach = np.zeros(n_trials)
    inputs: dict[tuple[str, int], tuple] = {}  # (metric, trial) -> what its methods were given
    for key, ts in groups.items():
        cam, cam_est = cams[key]
        for metric in METRICS:
            X = seams[metric][ts].reshape(-1, 3)
            uv = measure(cam, X, dist, sigma, rng)
            z = scenes.perturb(X[:, 2], known_sigma, rng)
            for i, t in enumerate(ts):
                part = slice(i * n, (i + 1) * n)
                inputs[metric, t] = (cam_est, uv[part], z[part])
                reach[t] = max(reach[t], covered_radius(intr, uv[part]))
            for mk, Xh in estimate(cam_est, uv, z, dist, run).items():
                err[mk, metric][ts] = np.linalg.norm(Xh - X, axis=1).reshape(len(ts), n)
            if "crlb" in run:
                bound[metric][ts] = crlb_rms(cam, X, sigma, n)

    rows = Rows("eye_in_hand", sweep, x, chunk, first)
    for (method, variant), metric in err:
        value, failed = trial_rms(err[(method, variant), metric])

        def rerun(t, method=method, variant=variant, metric=metric):
            estimate_one(*inputs[metric, t], dist, method, variant, errors="raise")

        default = f"{method}/{variant}: degenerate point (ray parallel to or behind the plane)"
        rows.add(method, variant, metric, value, failed, trial_reasons(failed, rerun, default))
    for metric in METRICS if "crlb" in run else ():
        rows.add("crlb", "", metric, bound[metric], None, "crlb: ray parallel to the plane")
    rows.add(SCENE, "", "covered_radius", reach)
    return rows


def run_chunk(
    config: Mapping, sweep: str, x: float, chunk: int, n_trials: int, rng: np.random.Generator
) -> pd.DataFrame:
    """:func:`run_rows` as a tidy frame (the study contract, :mod:`eyebench.study.registry`)."""
    return run_rows(config, sweep, x, chunk, n_trials, rng).frame()
