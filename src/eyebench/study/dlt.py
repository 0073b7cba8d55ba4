"""Fixed-camera calibration study: the paper's DLT (eq. 3-1, a34 = 1) against the baselines.

Scene: one fixed camera (:func:`eyebench.scenes.setups.fixed_study_camera`, the preset
``camera`` of :mod:`eyebench.scenes.presets`: ``heikkila_fixed`` by default, the 768 x 576,
41 degree camera of Heikkila's rig; ``legacy_fixed`` the first synthetic one) looking at the
base origin, 1000 mm away. Each trial draws ``n_points`` calibration points and ``n_test``
held-out points (:func:`trial_points`: by default spread over 90 % of each image side, in a slab
300 mm deep around the base origin; ``volume: cube``, the legacy scene: uniform in a cube of side
``cube_mm``; the ``scene//covered_radius`` rows say how far the points reach, 1 = an image
corner), images the
calibration points with Gaussian pixel noise ``sigma_px`` and calibrates. The pixels are those
of a pinhole camera (the paper's DLT has no distortion model; the real-data study measures what
a real lens adds).

World coordinates. The calibration runs in a world frame whose origin lies on the optical axis
at signed depth ``origin_depth_mm`` from the lens (1000 mm: the base origin, the nominal), and
whose unit is ``1 / unit_scale`` mm (``unit_scale`` = 1: mm, 0.001: m), i.e. ``X_world =
unit_scale (X_base - origin)`` (:func:`eyebench.scenes.setups.world_frame`). The paper's
normalisation a34 = 1 fixes the third homogeneous coordinate of the world origin's image to 1,
which is impossible when the origin lies on the camera's principal plane (depth 0) and
ill-conditioned near it; the other methods are invariant to the world frame.

Methods: ``paper`` (:func:`eyebench.paper.dlt_calibrate`, OLS with a34 = 1, vectorised over
trials), ``normalized`` (Hartley's normalised DLT, vectorised), ``gold`` (normalised DLT + LM on
the reprojection error; loops over trials) and ``opencv`` (cv2.calibrateCameraExtended, no
distortion, zero skew; loops over trials), and ``crlb`` (the bounds of
:func:`eyebench.bounds.crlb_dlt_reprojection` and :func:`eyebench.bounds.crlb_dlt_location`).

Metrics on the held-out points, against their exact pixels (so that only the calibration error
counts): ``reproj_px``, the RMS reprojection error, px; ``err3d_mm``, the RMS 3D error of the
held-out points located from their exact pixels with their z known
(:func:`eyebench.paper.locate_with_known`), mm.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING

import numpy as np

from eyebench import DegenerateGeometryError, baselines, bounds, paper, scenes
from eyebench.scenes.presets import camera_preset, covered_radius
from eyebench.scenes.setups import (
    CUBE_SIDE,
    cube_points,
    fixed_study_camera,
    frustum_points,
    world_frame,
)
from eyebench.study._common import (
    Rows,
    condition,
    failure_reason,
    first_trial,
    selected_methods,
    trial_rms,
)

if TYPE_CHECKING:
    import pandas as pd

METHODS = ("paper", "normalized", "gold", "opencv")
#: What ``methods`` in the config may select (every method and the bound).
METHOD_LABELS = (*METHODS, "crlb")
METRICS = ("reproj_px", "err3d_mm")
#: Pseudo-method of the rows that describe the scene (``covered_radius``).
SCENE = "scene"


def study_camera(section: Mapping) -> tuple[paper.PaperCamera, scenes.Intrinsics]:
    """The fixed camera of a section (its ``camera`` preset) and its intrinsics."""
    intr = camera_preset(section.get("camera", "heikkila_fixed")).intrinsics
    return fixed_study_camera(intr), intr


def trial_points(
    section: Mapping,
    rng: np.random.Generator,
    cam: paper.PaperCamera,
    intr: scenes.Intrinsics,
    n_trials: int,
    n_cal: int,
    n_test: int,
) -> tuple[np.ndarray, np.ndarray]:
    """Calibration and test points of a section: ``(T, n_cal, 3)``, ``(T, n_test, 3)``, mm.

    ``volume: frustum`` (default): over the whole image (``image_fill`` of each side), in a
    slab ``depth_mm`` thick around the base origin (:func:`eyebench.scenes.setups
    .frustum_points`); ``volume: cube``: uniform in the cube of side ``cube_mm`` around the
    base origin (:func:`eyebench.scenes.setups.cube_points`, the legacy scene).
    """
    volume = section.get("volume", "frustum")
    if volume == "cube":
        side = float(section.get("cube_mm", CUBE_SIDE))
        return cube_points(rng, n_trials, n_cal, side), cube_points(rng, n_trials, n_test, side)
    if volume != "frustum":
        raise ValueError(f"volume: expected 'frustum' or 'cube', got {volume!r}")
    depth, fill = float(section.get("depth_mm", 300.0)), float(section.get("image_fill", 0.9))
    return (
        frustum_points(rng, cam, intr, n_trials, n_cal, depth, fill),
        frustum_points(rng, cam, intr, n_trials, n_test, depth, fill),
    )


def coverage(intr: scenes.Intrinsics, *uv: np.ndarray) -> np.ndarray:
    """Per-trial covered radius of the pixels ``uv`` (each (T, n, 2)), shape (T,)."""
    return np.array(
        [covered_radius(intr, np.concatenate([u[t] for u in uv])) for t in range(uv[0].shape[0])]
    )


def pixels(cam: paper.PaperCamera, X: np.ndarray) -> np.ndarray:
    """Exact pixels of base points of shape (..., n, 3) -> (..., n, 2)."""
    return scenes.true_pixels(cam, X.reshape(-1, 3)).reshape(*X.shape[:-1], 2)


def per_trial(fn: Callable, points: np.ndarray, uv: np.ndarray) -> tuple[np.ndarray, list[str]]:
    """Run a calibration per trial, catching its failures: ``(P (T, 3, 4), reasons (T,))``."""
    T = points.shape[0]
    P = np.full((T, 3, 4), np.nan)
    reasons = [""] * T
    for t in range(T):
        try:
            P[t] = fn(points[t], uv[t])
        except (DegenerateGeometryError, RuntimeError, np.linalg.LinAlgError) as exc:
            reasons[t] = failure_reason(exc)
    return P, reasons


def batched(fn: Callable, points: np.ndarray, uv: np.ndarray) -> tuple[np.ndarray, list[str]]:
    """Run a vectorised calibration; if any trial fails, fall back to :func:`per_trial`."""
    try:
        return fn(points, uv), [""] * points.shape[0]
    except (DegenerateGeometryError, RuntimeError, np.linalg.LinAlgError):
        return per_trial(fn, points, uv)


def calibrate_paper(points: np.ndarray, uv: np.ndarray) -> tuple[np.ndarray, list[str]]:
    """The paper's DLT on every trial at once (batched, errors masked)."""
    try:
        P, ok = paper.dlt_calibrate(points, uv, errors="mask")
    except DegenerateGeometryError as exc:  # too few points: every trial fails
        return np.full((points.shape[0], 3, 4), np.nan), [failure_reason(exc)] * points.shape[0]
    reasons = ["" if o else "dlt_calibrate: degenerate (coplanar points or a34 = 0)" for o in ok]
    return P, reasons


def _opencv_one(size: tuple[int, int]) -> Callable:
    def fn(points: np.ndarray, uv: np.ndarray) -> np.ndarray:
        res = baselines.calibrate_opencv([points], [uv], size, distortion="none")
        return baselines.projection_from_calibration(res.K, res.rvecs[0], res.tvecs[0])

    return fn


def calibrate(
    method: str, points: np.ndarray, uv: np.ndarray, intr: scenes.Intrinsics
) -> tuple[np.ndarray, list[str]]:
    """Calibrate every trial with one method: ``(P (T, 3, 4), failure reasons (T,))``.

    ``intr`` gives the image size OpenCV needs."""
    if method == "paper":
        return calibrate_paper(points, uv)
    if method == "normalized":
        return batched(baselines.dlt_normalized, points, uv)
    if method == "gold":
        return per_trial(baselines.dlt_gold_standard, points, uv)
    if method == "opencv":
        return per_trial(_opencv_one((intr.width, intr.height)), points, uv)
    raise ValueError(f"method: expected one of {METHODS}, got {method!r}")


def project_batch(P: np.ndarray, X: np.ndarray) -> np.ndarray:
    """Pixels of points X (T, M, 3) under cameras P (T, 3, 4): (T, M, 2); NaN for NaN P."""
    Xh = np.concatenate([X, np.ones((*X.shape[:-1], 1))], axis=-1)
    x = np.einsum("tij,tmj->tmi", P, Xh)
    with np.errstate(divide="ignore", invalid="ignore"):
        return x[..., :2] / x[..., 2:]


def locate_batch(P: np.ndarray, uv: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Points located from pixels uv (T, M, 2) with z (T, M) known: (T, M, 3), NaN if failed."""
    out = np.full((*uv.shape[:-1], 3), np.nan)
    for t in range(P.shape[0]):
        if np.all(np.isfinite(P[t])):
            out[t] = paper.locate_with_known(P[t], uv[t], "z", z[t], errors="mask")[0]
    return out


def crlb_rows(
    cam: paper.PaperCamera, Xcal: np.ndarray, Xtest: np.ndarray, sigma: float
) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """Per-trial bounds ``(reproj_px (T,), err3d_mm (T,), reasons)``, in the base frame.

    The bound on a reprojected pixel or a located point does not depend on the world frame the
    camera is calibrated in, so it is computed once in base coordinates.
    """
    T = Xcal.shape[0]
    if sigma == 0.0:
        return np.zeros(T), np.zeros(T), [""] * T
    P = paper.projection_matrix(cam)
    rep, loc, reasons = np.full(T, np.nan), np.full(T, np.nan), [""] * T
    for t in range(T):
        try:
            rep[t] = bounds.crlb_dlt_reprojection(P, Xcal[t], Xtest[t], sigma)
            C = bounds.crlb_dlt_location(
                P, Xcal[t], Xtest[t], "z", sigma, include_pixel_noise=False
            )
            loc[t] = np.sqrt(np.mean(np.trace(C, axis1=1, axis2=2)))
        except (DegenerateGeometryError, np.linalg.LinAlgError) as exc:
            reasons[t] = failure_reason(exc)
    return rep, loc, reasons


def run_rows(
    config: Mapping, sweep: str, x: float, chunk: int, n_trials: int, rng: np.random.Generator
) -> Rows:
    """Run ``n_trials`` calibration trials at one sweep point (the study contract)."""
    cond = condition(config, sweep, x)
    cam, intr = study_camera(config)
    n_cal, n_test = int(round(cond["n_points"])), int(config["n_test"])
    sigma, scale = float(cond["sigma_px"]), float(cond["unit_scale"])
    Xcal, Xtest = trial_points(config, rng, cam, intr, n_trials, n_cal, n_test)
    uv_cal = pixels(cam, Xcal)
    uv_cal = scenes.add_pixel_noise(uv_cal.reshape(-1, 2), sigma, rng).reshape(uv_cal.shape)
    uv_test = pixels(cam, Xtest)
    _, T = world_frame(cam, float(cond["origin_depth_mm"]), scale)
    Wcal = Xcal @ T[:3, :3].T + T[:3, 3]
    Wtest = Xtest @ T[:3, :3].T + T[:3, 3]

    rows = Rows("dlt", sweep, x, chunk, first_trial(config, chunk))
    run = selected_methods(config, METHOD_LABELS)
    for method in METHODS:
        if method not in run:
            continue
        P, reasons = calibrate(method, Wcal, uv_cal, intr)
        rep = np.linalg.norm(project_batch(P, Wtest) - uv_test, axis=-1)
        value, failed = trial_rms(rep)
        rows.add(method, "", "reproj_px", value, failed, _reasons(reasons, method))
        located = locate_batch(P, uv_test, Wtest[..., 2])
        err = np.linalg.norm(located - Wtest, axis=-1) / scale
        value, failed = trial_rms(err)
        rows.add(method, "", "err3d_mm", value, failed, _reasons(reasons, method, "locate"))
    if "crlb" in run:
        rep, loc, reasons = crlb_rows(cam, Xcal, Xtest, sigma)
        rows.add("crlb", "", "reproj_px", rep, None, _reasons(reasons, "crlb"))
        rows.add("crlb", "", "err3d_mm", loc, None, _reasons(reasons, "crlb"))
    rows.add(SCENE, "", "covered_radius", coverage(intr, uv_cal, uv_test))
    return rows


def _reasons(reasons: list[str], method: str, stage: str = "calibration") -> np.ndarray:
    """Failure reasons; a trial whose calibration succeeded but whose metric is NaN failed later."""
    default = f"{method}: {stage} failed or gave a non-finite result"
    return np.array([r or default for r in reasons], dtype=object)


def run_chunk(
    config: Mapping, sweep: str, x: float, chunk: int, n_trials: int, rng: np.random.Generator
) -> pd.DataFrame:
    """:func:`run_rows` as a tidy frame (the study contract, :mod:`eyebench.study.registry`)."""
    return run_rows(config, sweep, x, chunk, n_trials, rng).frame()
