"""Single-image location with one known coordinate (paper section 3.2), fixed camera.

Scene: the camera (config ``camera``) and points (``volume``) of :mod:`eyebench.study.dlt`
(:mod:`eyebench.scenes.setups`); ``scene//covered_radius`` says how far the pixels reach.
Each trial calibrates the camera from ``n_cal`` points with pixel noise ``sigma_px``, then
locates ``n_test`` new points from their pixels (same noise) with their base z known
up to a Gaussian error ``known_error_mm``
(:func:`eyebench.scenes.perturb`), by :func:`eyebench.paper.locate_with_known`.

Methods differ in the projection matrix used: ``paper`` (the paper's DLT, a34 = 1), ``gold``
(gold-standard calibration), ``true`` (the exact P: only the measurement noise and the
known-coordinate error remain); ``crlb`` is :func:`eyebench.bounds.crlb_dlt_location` (pixel
noise of calibration and measurement; the known coordinate exact).

Metric ``err3d_mm``: per trial, the RMS 3D error of the located points, mm.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np

from eyebench import DegenerateGeometryError, bounds, paper, scenes
from eyebench.study import dlt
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

METHODS = ("paper", "gold", "true")
#: What ``methods`` in the config may select (every method and the bound).
METHOD_LABELS = (*METHODS, "crlb")
METRICS = ("err3d_mm",)


def run_rows(
    config: Mapping, sweep: str, x: float, chunk: int, n_trials: int, rng: np.random.Generator
) -> Rows:
    """Run ``n_trials`` location trials at one sweep point (the study contract)."""
    cond = condition(config, sweep, x)
    cam, intr = dlt.study_camera(config)
    n_cal, n_test = int(config["n_cal"]), int(config["n_test"])
    sigma = float(cond["sigma_px"])
    Xcal, Xtest = dlt.trial_points(config, rng, cam, intr, n_trials, n_cal, n_test)
    uv_cal = dlt.pixels(cam, Xcal)
    uv_cal = scenes.add_pixel_noise(uv_cal.reshape(-1, 2), sigma, rng).reshape(uv_cal.shape)
    uv_test = dlt.pixels(cam, Xtest)
    uv_test = scenes.add_pixel_noise(uv_test.reshape(-1, 2), sigma, rng).reshape(uv_test.shape)
    z_known = scenes.perturb(Xtest[..., 2], float(cond["known_error_mm"]), rng)

    rows = Rows("locate", sweep, x, chunk, first_trial(config, chunk))
    P_true = np.broadcast_to(paper.projection_matrix(cam), (n_trials, 3, 4))
    run = selected_methods(config, METHOD_LABELS)
    for method in METHODS:
        if method not in run:
            continue
        if method == "true":
            P, reasons = P_true, [""] * n_trials
        else:
            P, reasons = dlt.calibrate(method, Xcal, uv_cal, intr)
        located = dlt.locate_batch(P, uv_test, z_known)
        value, failed = trial_rms(np.linalg.norm(located - Xtest, axis=-1))
        rows.add(method, "", "err3d_mm", value, failed, dlt._reasons(reasons, method, "locate"))
    if "crlb" in run:
        rows.add("crlb", "", "err3d_mm", *crlb(cam, Xcal, Xtest, sigma))
    rows.add(dlt.SCENE, "", "covered_radius", dlt.coverage(intr, uv_cal, uv_test))
    return rows


def crlb(cam, Xcal: np.ndarray, Xtest: np.ndarray, sigma: float):
    """Per-trial RMS of ``sqrt(trace CRLB)`` of the located points: ``(value, failed, reasons)``."""
    T = Xcal.shape[0]
    if sigma == 0.0:
        return np.zeros(T), np.zeros(T, dtype=bool), ""
    P = paper.projection_matrix(cam)
    value, reasons = np.full(T, np.nan), np.full(T, "", dtype=object)
    for t in range(T):
        try:
            C = bounds.crlb_dlt_location(P, Xcal[t], Xtest[t], "z", sigma)
            value[t] = np.sqrt(np.mean(np.trace(C, axis1=1, axis2=2)))
        except (DegenerateGeometryError, np.linalg.LinAlgError) as exc:
            reasons[t] = failure_reason(exc)
    return value, ~np.isfinite(value), reasons


def run_chunk(
    config: Mapping, sweep: str, x: float, chunk: int, n_trials: int, rng: np.random.Generator
) -> pd.DataFrame:
    """:func:`run_rows` as a tidy frame (the study contract, :mod:`eyebench.study.registry`)."""
    return run_rows(config, sweep, x, chunk, n_trials, rng).frame()
