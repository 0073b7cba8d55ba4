"""Two-camera triangulation study: the paper's eq. (3-2) against the textbook methods.

Scene: two fixed cameras (:func:`eyebench.scenes.setups.converging_rig`, both the preset
``camera`` of :mod:`eyebench.scenes.presets`: ``stereo_left`` by default, the 640 x 480,
62 degree camera of OpenCV's stereo sample; ``legacy_fixed`` the first synthetic one) whose
optical axes converge at ``convergence_deg`` on the centre of the work volume, ``distance_mm``
from the baseline midpoint (so ``baseline = 2 distance tan(convergence / 2)``). Each trial draws
``n_points`` points uniformly in a cube of side ``extent_mm`` around the centre and adds
Gaussian pixel noise ``sigma_px`` to both images (pinhole pixels: the paper's eq. 3-2 has no
distortion model). ``scene//covered_radius``: how far the trial's pixels reach in the two
images (the larger), 1 = an image corner. The cameras are known exactly (their true P),
so the methods differ only in how they triangulate.

Methods: ``paper`` (eq. 3-2, 4x3 linear least squares), ``opencv`` (cv2.triangulatePoints,
homogeneous DLT), ``midpoint`` (midpoint of the common perpendicular), ``optimal``
(Hartley-Sturm via cv2.correctMatches), ``mid2`` and ``wmid2`` (Lee & Civera 2019),
``lindstrom`` (Lindstrom 2010, niter2), the same three as mrcal implements them
(methods ``mrcal/mid2``, ``mrcal/wmid2``, ``mrcal/lindstrom``, with no variant),
and ``crlb``: the Cramer-Rao bound of an unbiased
estimator (:func:`eyebench.bounds.crlb_triangulation`), reported as a pseudo-method with the
same metric so that efficiencies can be computed from the tidy table.

Metric ``err3d_mm``: per trial, the RMS over its points of the 3D distance to the truth, mm
(for ``crlb``: the RMS over the points of ``sqrt(trace(CRLB))``).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np

from eyebench import baselines, bounds, paper, scenes
from eyebench.baselines import mrcal_triangulation
from eyebench.scenes.presets import camera_preset, covered_radius
from eyebench.scenes.setups import converging_rig
from eyebench.study._common import (
    Rows,
    condition,
    first_trial,
    selected_methods,
    trial_reasons,
    trial_rms,
)

if TYPE_CHECKING:
    import pandas as pd

METHODS = {
    "paper": paper.triangulate,
    "opencv": baselines.triangulate_opencv,
    "midpoint": baselines.triangulate_midpoint,
    "optimal": baselines.triangulate_optimal,
    "mid2": baselines.triangulate_mid2,
    "wmid2": baselines.triangulate_wmid2,
    "lindstrom": baselines.triangulate_lindstrom,
    "mrcal/mid2": mrcal_triangulation.triangulate_mrcal_mid2,
    "mrcal/wmid2": mrcal_triangulation.triangulate_mrcal_wmid2,
    "mrcal/lindstrom": mrcal_triangulation.triangulate_mrcal_lindstrom,
}
#: What ``methods`` in the config may select (every method and the bound).
METHOD_LABELS = (*METHODS, "crlb")
METRICS = ("err3d_mm",)


def crlb_rms(P1, P2, X, sigma: float, n_trials: int, n: int):
    """Per-trial RMS over the points of ``sqrt(trace CRLB)`` (0 at zero noise)."""
    if sigma == 0.0:
        return np.zeros(n_trials), np.zeros(n_trials, dtype=bool), ""
    cov, ok = bounds.crlb_triangulation(P1, P2, X, sigma, errors="mask")
    trace = np.trace(cov, axis1=1, axis2=2)
    value, failed = trial_rms(np.sqrt(trace).reshape(n_trials, n), ok.reshape(n_trials, n))
    return value, failed, "crlb: singular Fisher information"


def run_rows(
    config: Mapping, sweep: str, x: float, chunk: int, n_trials: int, rng: np.random.Generator
) -> Rows:
    """Run ``n_trials`` triangulation trials at one sweep point (the study contract)."""
    cond = condition(config, sweep, x)
    intr = camera_preset(config.get("camera", "stereo_left")).intrinsics
    cam1, cam2 = converging_rig(cond, intr)
    P1, P2 = paper.projection_matrix(cam1), paper.projection_matrix(cam2)
    n, half = int(config["n_points"]), float(config["extent_mm"]) / 2.0
    X = rng.uniform(-half, half, size=(n_trials * n, 3))
    for cam in (cam1, cam2):
        if not np.all(scenes.in_view(cam, X, intr)):
            raise ValueError(f"triangulation: condition {cond} puts points outside an image")
    sigma = float(cond["sigma_px"])
    uv1 = scenes.add_pixel_noise(scenes.true_pixels(cam1, X), sigma, rng)
    uv2 = scenes.add_pixel_noise(scenes.true_pixels(cam2, X), sigma, rng)
    rows = Rows("triangulation", sweep, x, chunk, first_trial(config, chunk))
    run = selected_methods(config, METHOD_LABELS)
    for name, method in METHODS.items():
        if name not in run:
            continue
        Xh, ok = method(P1, P2, uv1, uv2, errors="mask")
        err = np.linalg.norm(Xh - X, axis=1).reshape(n_trials, n)
        value, failed = trial_rms(err, ok.reshape(n_trials, n))

        def rerun(t, method=method):
            part = slice(t * n, (t + 1) * n)
            method(P1, P2, uv1[part], uv2[part], errors="raise")

        reasons = trial_reasons(failed, rerun, f"{name}: degenerate geometry")
        rows.add(name, "", "err3d_mm", value, failed, reasons)
    if "crlb" in run:
        rows.add("crlb", "", "err3d_mm", *crlb_rms(P1, P2, X, sigma, n_trials, n))
    reach = [
        max(
            covered_radius(intr, uv1[t * n : (t + 1) * n]),
            covered_radius(intr, uv2[t * n : (t + 1) * n]),
        )
        for t in range(n_trials)
    ]
    rows.add("scene", "", "covered_radius", reach)
    return rows


def run_chunk(
    config: Mapping, sweep: str, x: float, chunk: int, n_trials: int, rng: np.random.Generator
) -> pd.DataFrame:
    """:func:`run_rows` as a tidy frame (the study contract, :mod:`eyebench.study.registry`)."""
    return run_rows(config, sweep, x, chunk, n_trials, rng).frame()
