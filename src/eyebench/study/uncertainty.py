"""Uncertainty study: does each method's error bar tell the truth? (issue 14)

For the scenes of the target studies (eye-in-hand, fixed-camera calibration, location,
triangulation, hand-eye), every trial records each measured point's error and each method's
predicted covariance of it (:mod:`eyebench.uncertainty`), so that the summary can compare the
prediction with the Monte-Carlo spread point by point and count how often the truth lies inside
the predicted 95 % region.

Sweeps are named ``<target>__<parameter>`` (e.g. ``triangulation__convergence_deg``): the
target study's scene at its nominal condition (``nominal.<target>`` of this section, copied from
the target study's defaults) with that parameter set to ``x``. The default config runs a subset
of the target studies' sweep points (those where the error bars are expected to change:
narrow convergence, few calibration points, an origin near the principal plane, robot pose
error, unmodelled distortion, the psi = 0 simplification), at 200 trials each, to stay near a
minute of CPU.

Scenes. Unlike the target studies, the points do not change from trial to trial: each sweep
point draws its scene (points, calibration points, robot pose) once from a generator seeded by
``scene_seed`` and the target, and the trials repeat only the noise, so that each point has a
Monte-Carlo spread to compare with its predicted covariance. The chunk's generator draws the
noise.

Methods (``estimator/prediction``; the estimator's error, the prediction's covariance):

- ``triangulation``: ``paper/propagated`` (eq. 3-2, analytic), ``opencv/propagated`` and
  ``midpoint/propagated`` (central differences), ``optimal/propagated`` (Gauss-Newton at the
  estimate); ``paper/crlb`` and ``optimal/crlb`` (the bound as the error bar).
- ``dlt`` (quantities ``reproj``, held-out reprojections from their exact pixels, px; ``located``,
  held-out points located from exact pixels with z known, mm; ``fx`` .. ``cy``, OpenCV's
  intrinsics, px): ``paper/propagated`` (eq. 3-1's own Jacobian, known sigma),
  ``paper/sigma_hat`` (the same with sigma estimated from the calibration's residuals, what a user
  without a noise model computes), ``gold/propagated``, ``paper/crlb``, ``gold/crlb``, and
  ``opencv/opencv_std`` (``calibrateCameraExtended``'s standard deviations of fx, fy, cx, cy).
- ``locate`` (``located``, mm; calibration, test-pixel and known-coordinate error):
  ``paper/propagated``, ``gold/propagated``, ``true/propagated`` (exact camera), ``gold/crlb``.
- ``eye_in_hand`` (``seam``, mm): ``corrected/propagated`` (eqs. 2-3..2-8 corrected, analytic,
  pixel and known-coordinate noise, the camera the robot reports), ``corrected/crlb``,
  ``corrected_psi0/propagated`` (eq. 2-1's psi = 0 matrix), ``printed/propagated`` (central
  differences of the printed formula), ``opencv/propagated`` (central differences of the OpenCV
  route, which knows the distortion).
- ``handeye`` (``seam``, mm): after the hand-eye calibration of :mod:`eyebench.study.handeye`'s
  trial (intrinsics by OpenCV, mount by PARK), ``park/measurement`` (the corrected
  back-projection's covariance from the measurement noise only, with the estimated camera) and
  ``park/calibration`` (the same plus OpenCV's intrinsic standard deviations propagated by
  central differences); and ``reproj_park/refined``: the mount refined on the corners'
  reprojection error (:func:`eyebench.handeye.refine.refine_hand_eye`, started from PARK),
  whose Gauss-Newton covariance of the mount is propagated too (central differences). The
  closed-form methods report no covariance of their mount, so the first two error bars leave
  the mount's error out; none holds the robot's joint error.

Tidy rows: method = estimator, variant = prediction, metric ``<quantity>:<point>:e<j>`` (the
error's component j) and ``<quantity>:<point>:c<jk>`` (the predicted covariance's entry, j <= k),
one row per trial.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np

from eyebench import DegenerateGeometryError, baselines, bounds, paper, scenes
from eyebench import uncertainty as unc
from eyebench.scenes import setups
from eyebench.study._common import Rows, deg, first_trial, selected_methods
from eyebench.study.numbers import (
    SWEEP_UNITS,
    fmt_number,
    fmt_percent,
    fmt_quantity,
    fmt_ratio,
    fmt_x,
)

if TYPE_CHECKING:  # a chunk job does not import pandas (the summary and figures do)
    import pandas as pd

STUDY = "uncertainty"
#: Separates the target study from its parameter in a sweep name.
SEP = "__"
TARGETS = ("eye_in_hand", "dlt", "locate", "triangulation", "handeye")
#: The labels ``estimator/prediction`` each target runs.
LABELS = {
    "triangulation": (
        "paper/propagated",
        "paper/crlb",
        "opencv/propagated",
        "midpoint/propagated",
        "optimal/propagated",
        "optimal/crlb",
    ),
    "dlt": (
        "paper/propagated",
        "paper/sigma_hat",
        "paper/crlb",
        "gold/propagated",
        "gold/crlb",
        "opencv/opencv_std",
    ),
    "locate": ("paper/propagated", "gold/propagated", "true/propagated", "gold/crlb"),
    "eye_in_hand": (
        "corrected/propagated",
        "corrected/crlb",
        "corrected_psi0/propagated",
        "printed/propagated",
        "opencv/propagated",
    ),
    "handeye": ("park/measurement", "park/calibration", "reproj_park/refined"),
}
#: What ``methods`` in the config may select.
METHOD_LABELS = tuple(dict.fromkeys(label for labels in LABELS.values() for label in labels))
#: Quantities and their units.
UNITS = {
    "point": "mm",
    "reproj": "px",
    "located": "mm",
    "seam": "mm",
    "fx": "px",
    "fy": "px",
    "cx": "px",
    "cy": "px",
}
METRICS = tuple(UNITS)


def split_sweep(sweep: str) -> tuple[str, str]:
    """``"dlt__n_points"`` -> ``("dlt", "n_points")``."""
    target, sep, param = sweep.partition(SEP)
    if not sep or target not in TARGETS or not param:
        raise ValueError(
            f"sweep: expected '<target>{SEP}<parameter>' with a target of {list(TARGETS)}, "
            f"got {sweep!r}"
        )
    return target, param


def condition(section: Mapping, sweep: str, x: float) -> tuple[str, dict]:
    """The target and its nominal condition with the swept parameter set to ``x``."""
    target, param = split_sweep(sweep)
    cond = dict(section["nominal"][target])
    if param not in cond:
        raise ValueError(
            f"sweep {sweep!r}: {param!r} is not a parameter of nominal.{target} ({sorted(cond)})"
        )
    cond[param] = float(x)
    return target, cond


def scene_rng(section: Mapping, target: str) -> np.random.Generator:
    """The generator of a target's scene: the same points at every sweep point and chunk."""
    return np.random.default_rng([int(section["scene_seed"]), TARGETS.index(target)])


# ------------------------------------------------------------------------------ rows


class _Recorder:
    """Collects, per (estimator, prediction, quantity), the errors and covariances of a chunk."""

    def __init__(self, run: frozenset[str]):
        self.run = run
        self.items: list[tuple[str, str, str, np.ndarray, np.ndarray, str]] = []

    def wants(self, label: str) -> bool:
        return label in self.run

    def add(self, label: str, quantity: str, err, cov, reason) -> None:
        """``err`` (T, N, k), ``cov`` (T, N, k, k) or (N, k, k) (the same every trial).

        ``reason``: the failure reason, one string or one per trial (``""``: the default below).
        """
        if not self.wants(label):
            return
        err = np.asarray(err, dtype=np.float64)
        cov = np.asarray(cov, dtype=np.float64)
        if cov.ndim == 3:
            cov = np.broadcast_to(cov, (err.shape[0], *cov.shape))
        est, pred = label.split("/")
        if not isinstance(reason, str):
            default = f"{label}: the estimate or its prediction is not finite"
            reason = np.array([r or default for r in reason], dtype=object)
        self.items.append((est, pred, quantity, err, cov, reason))

    def fill(self, rows: Rows) -> Rows:
        for est, pred, quantity, err, cov, reason in self.items:
            T, N, k = err.shape
            for i in range(N):
                bad = ~(np.all(np.isfinite(err[:, i]), axis=-1))
                bad |= ~np.all(np.isfinite(cov[:, i]), axis=(-2, -1))
                for j in range(k):
                    rows.add(est, pred, f"{quantity}:{i}:e{j}", err[:, i, j], bad, reason)
                for j in range(k):
                    for m in range(j, k):
                        rows.add(est, pred, f"{quantity}:{i}:c{j}{m}", cov[:, i, j, m], bad, reason)
        return rows


#: The uncertainty study's scenes keep the first synthetic (pinhole, distortion-free) cameras:
#: every error bar it checks models pixel noise through a pinhole camera, so a lens would only
#: add a known, unmodelled bias (the eye-in-hand study measures that bias).
LEGACY_FIXED = scenes.FIXED_INTRINSICS

# ---------------------------------------------------------------------------- targets


def _noisy(uv: np.ndarray, sigma: float, T: int, rng: np.random.Generator) -> np.ndarray:
    """``T`` noisy copies of pixels (N, 2): (T, N, 2)."""
    return uv + sigma * rng.standard_normal((T, *uv.shape))


def _triangulation(section, cond, T, rng, rec: _Recorder) -> None:
    cam1, cam2 = setups.converging_rig(cond, LEGACY_FIXED)
    P1, P2 = paper.projection_matrix(cam1), paper.projection_matrix(cam2)
    half = float(cond["extent_mm"]) / 2.0
    X = scene_rng(section, "triangulation").uniform(-half, half, size=(int(section["n_points"]), 3))
    sigma = float(cond["sigma_px"])
    n = X.shape[0]
    uv1 = _noisy(scenes.true_pixels(cam1, X), sigma, T, rng).reshape(-1, 2)
    uv2 = _noisy(scenes.true_pixels(cam2, X), sigma, T, rng).reshape(-1, 2)
    crlb = unc.crlb_triangulation(P1, P2, X, sigma)
    fns = {
        "paper": paper.triangulate,
        "opencv": baselines.triangulate_opencv,
        "midpoint": baselines.triangulate_midpoint,
        "optimal": baselines.triangulate_optimal,
    }
    for name, fn in fns.items():
        if not any(rec.wants(f"{name}/{p}") for p in ("propagated", "crlb")):
            continue
        Xh, _ = fn(P1, P2, uv1, uv2, errors="mask")
        err = (Xh - np.tile(X, (T, 1))).reshape(T, n, 3)
        if name == "paper":
            C = unc.cov_triangulation_paper(P1, P2, uv1, uv2, sigma, Xh)
        elif name == "optimal":
            C = unc.cov_triangulation_gauss_newton(P1, P2, np.nan_to_num(Xh), sigma)
        else:

            def at(a, b, fn=fn):
                return fn(P1, P2, a, b, errors="mask")[0]

            C = unc.cov_per_point_numerical(at, [uv1, uv2], [sigma, sigma])
        reason = f"{name}: degenerate triangulation (parallel rays or behind a camera)"
        rec.add(f"{name}/propagated", "point", err, C.reshape(T, n, 3, 3), reason)
        rec.add(f"{name}/crlb", "point", err, crlb, reason)


def _per_trial(fn, T: int, reasons: list[str]):
    """``fn(t)`` for every trial; a failure is NaN with its reason."""
    out = []
    for t in range(T):
        try:
            out.append(fn(t))
        except (DegenerateGeometryError, RuntimeError, np.linalg.LinAlgError) as exc:
            reasons[t] = f"{type(exc).__name__}: {exc}"[:200]
            out.append(None)
    return out


def _stack(items: list, shape: tuple) -> np.ndarray:
    return np.stack([np.full(shape, np.nan) if a is None else np.asarray(a) for a in items])


def _dlt(section, cond, T, rng, rec: _Recorder) -> None:
    cam = setups.fixed_study_camera(LEGACY_FIXED)
    srng = scene_rng(section, "dlt")
    n_cal, n_test = int(round(cond["n_points"])), int(section["n_points"])
    half = setups.CUBE_SIDE / 2.0
    Xcal = srng.uniform(-half, half, size=(n_cal, 3))
    Xtest = srng.uniform(-half, half, size=(n_test, 3))
    sigma, scale = float(cond["sigma_px"]), float(cond["unit_scale"])
    _, W = setups.world_frame(cam, float(cond["origin_depth_mm"]), scale)
    Wcal, Wtest = Xcal @ W[:3, :3].T + W[:3, 3], Xtest @ W[:3, :3].T + W[:3, 3]
    uv_cal = _noisy(scenes.true_pixels(cam, Xcal), sigma, T, rng)
    uv_test = scenes.true_pixels(cam, Xtest)
    P_world = paper.projection_matrix(cam) @ np.linalg.inv(W)

    def summaries(P_hat, C_a):
        """Reprojection and location errors and covariances of one calibration."""
        rep = baselines._common.project(P_hat, Wtest) - uv_test
        Cr = unc.cov_reprojection(P_hat, C_a, Wtest)
        loc = paper.locate_with_known(P_hat, uv_test, "z", Wtest[:, 2], errors="mask")[0]
        Cl = unc.cov_located(P_hat, None, "z", None, 0.0, 0.0, C_a, X=loc)
        return rep, Cr, (loc - Wtest) / scale, Cl / scale**2

    outs: dict[str, list] = {}
    fail: dict[str, list[str]] = {}
    need = {e for e in ("paper", "gold") if any(rec.wants(f"{e}/{p}") for p in LABELS_DLT[e])}
    # the bound at the true camera, the same every trial
    try:
        crlb_a = bounds.crlb_dlt(P_world, Wcal, sigma)
        crlb = (
            np.zeros((n_test, 2)),
            unc.cov_reprojection(P_world, crlb_a, Wtest),
            np.zeros((n_test, 3)),
            unc.cov_located(P_world, None, "z", None, 0.0, 0.0, crlb_a, X=Wtest) / scale**2,
        )
    except DegenerateGeometryError:
        crlb = None
    for est in sorted(need):
        fail[est] = [""] * T
        if est == "paper":
            P_all, ok = paper.dlt_calibrate(np.broadcast_to(Wcal, (T, n_cal, 3)), uv_cal, "mask")
            for t in np.flatnonzero(~ok):
                fail[est][t] = "dlt_calibrate: degenerate (coplanar points or a34 = 0)"

            def one(t, P_all=P_all, ok=ok):
                if not ok[t]:
                    raise DegenerateGeometryError(fail["paper"][t])
                C = unc.cov_dlt_paper(Wcal, uv_cal[t], sigma, P_all[t])
                s_hat = unc.residual_sigma(P_all[t], Wcal, uv_cal[t])
                return P_all[t], C, s_hat
        else:

            def one(t):
                P = baselines.dlt_gold_standard(Wcal, uv_cal[t])
                return P, unc.cov_dlt_gauss_newton(P, Wcal, sigma), np.nan

        outs[est] = _per_trial(one, T, fail[est])
    for est, items in outs.items():
        res = {"propagated": [], "sigma_hat": [], "crlb": []}
        for item in items:
            if item is None:
                for v in res.values():
                    v.append(None)
                continue
            P_hat, C_a, s_hat = item
            here = summaries(P_hat, C_a)
            res["propagated"].append(here)
            res["crlb"].append(None if crlb is None else (here[0], crlb[1], here[2], crlb[3]))
            if est == "paper":
                ratio = (s_hat / sigma) ** 2 if np.isfinite(s_hat) else np.nan
                res["sigma_hat"].append(summaries(P_hat, C_a * ratio))
        reason = fail[est]
        for pred, lst in res.items():
            label = f"{est}/{pred}"
            if not lst or not rec.wants(label):
                continue
            shapes = [(n_test, 2), (n_test, 2, 2), (n_test, 3), (n_test, 3, 3)]
            parts = [_stack([None if s is None else s[j] for s in lst], sh) for j, sh in
                     enumerate(shapes)]  # fmt: skip
            rec.add(label, "reproj", parts[0], parts[1], reason)
            rec.add(label, "located", parts[2], parts[3], reason)
    if rec.wants("opencv/opencv_std"):
        K_true, _ = paper.opencv_from_paper(cam)
        truth = K_true[[0, 1, 0, 1], [0, 1, 2, 2]]
        intr = scenes.FIXED_INTRINSICS
        reasons = [""] * T

        def cv(t):
            r = baselines.calibrate_opencv(
                [Wcal], [uv_cal[t]], (intr.width, intr.height), distortion="none"
            )
            return r.K[[0, 1, 0, 1], [0, 1, 2, 2]] - truth, r.std_intrinsics[:4]

        items = _per_trial(cv, T, reasons)
        err = _stack([None if i is None else i[0] for i in items], (4,))
        sd = _stack([None if i is None else i[1] for i in items], (4,))
        reason = reasons
        for j, q in enumerate(("fx", "fy", "cx", "cy")):
            rec.add(
                "opencv/opencv_std", q, err[:, None, j : j + 1], sd[:, None, j, None, None] ** 2,
                reason,
            )  # fmt: skip


#: The predictions of each calibrating estimator of the dlt target.
LABELS_DLT = {"paper": ("propagated", "sigma_hat", "crlb"), "gold": ("propagated", "crlb")}


def _locate(section, cond, T, rng, rec: _Recorder) -> None:
    cam = setups.fixed_study_camera(LEGACY_FIXED)
    P_true = paper.projection_matrix(cam)
    srng = scene_rng(section, "locate")
    half = setups.CUBE_SIDE / 2.0
    Xcal = srng.uniform(-half, half, size=(int(cond["n_cal"]), 3))
    Xtest = srng.uniform(-half, half, size=(int(section["n_points"]), 3))
    sigma, ks = float(cond["sigma_px"]), float(cond["known_error_mm"])
    uv_cal = _noisy(scenes.true_pixels(cam, Xcal), sigma, T, rng)
    uv_test = _noisy(scenes.true_pixels(cam, Xtest), sigma, T, rng)
    z = Xtest[:, 2] + ks * rng.standard_normal((T, Xtest.shape[0]))
    n = Xtest.shape[0]
    crlb = unc.crlb_located(P_true, Xtest, "z", sigma, ks, points_cal=Xcal)
    for est in ("paper", "gold", "true"):
        labels = [f"{est}/{p}" for p in ("propagated", "crlb")]
        if not any(rec.wants(label) for label in labels):
            continue
        reasons = [""] * T

        def one(t, est=est):
            if est == "true":
                P, C_a = P_true, None
            elif est == "paper":
                P = paper.dlt_calibrate(Xcal, uv_cal[t])
                C_a = unc.cov_dlt_paper(Xcal, uv_cal[t], sigma, P)
            else:
                P = baselines.dlt_gold_standard(Xcal, uv_cal[t])
                C_a = unc.cov_dlt_gauss_newton(P, Xcal, sigma)
            loc = paper.locate_with_known(P, uv_test[t], "z", z[t], errors="mask")[0]
            return loc - Xtest, unc.cov_located(P, None, "z", None, sigma, ks, C_a, X=loc)

        items = _per_trial(one, T, reasons)
        err = _stack([None if i is None else i[0] for i in items], (n, 3))
        C = _stack([None if i is None else i[1] for i in items], (n, 3, 3))
        reason = reasons
        rec.add(f"{est}/propagated", "located", err, C, reason)
        rec.add(f"{est}/crlb", "located", err, crlb, reason)


def _robot_pose(seed: int, psi: float) -> np.ndarray:
    return setups.robot_pose(np.random.default_rng([seed, 0]), psi)


def _eye_in_hand(section, cond, T, rng, rec: _Recorder) -> None:
    psi = deg(cond["psi_deg"])
    q = _robot_pose(int(section["scene_seed"]), psi)
    # the largest seam of the eye-in-hand study's range: its points reach out in the image,
    # where unmodelled distortion moves them most
    scene = scenes.eye_in_hand_scene(
        scene_rng(section, "eye_in_hand"), n=int(section["n_points"]), q=q, seam_size=(0.6, 0.6)
    )
    cam, X = scene.camera, np.asarray(scene.points)
    n = X.shape[0]
    sigma, ks, k1 = float(cond["sigma_px"]), float(cond["known_error_mm"]), float(cond["k1"])
    js = deg(cond["joint_sigma_deg"])
    uv = np.tile(scenes.true_pixels(cam, X), (T, 1))
    if k1 != 0.0:
        uv = scenes.distort_radial(cam, uv, k1)
    uv = (uv + sigma * rng.standard_normal(uv.shape)).reshape(T, n, 2)
    z = (X[:, 2] + ks * rng.standard_normal((T, n))).reshape(T, n)
    cams = (
        [scenes.hand_camera(scenes.PUMA560, scenes.joint_noise(q, js, rng)) for _ in range(T)]
        if js > 0.0
        else [cam]
    )
    groups = [(cams[0], np.arange(T))] if len(cams) == 1 else [(c, [t]) for t, c in enumerate(cams)]
    dist = np.array([k1, 0.0, 0.0, 0.0, 0.0])

    def estimator(name, c):
        if name == "opencv":
            K, cam2base_cv = paper.opencv_from_paper(c)

            def fn(a, b):
                return baselines.backproject_opencv(K, dist, cam2base_cv, a, "z", b[:, 0], "mask")[
                    0
                ]
        else:
            variant = "printed" if name == "printed" else "corrected"

            def fn(a, b):
                return paper.backproject(
                    c, a, "z", b[:, 0], variant, psi_zero=name == "corrected_psi0", errors="mask"
                )[0]

        return fn

    crlb = unc.crlb_located(paper.projection_matrix(cam), X, "z", sigma, ks)
    for name in ("corrected", "corrected_psi0", "printed", "opencv"):
        labels = [f"{name}/{p}" for p in ("propagated", "crlb")]
        if not any(rec.wants(label) for label in labels):
            continue
        err, C = np.full((T, n, 3), np.nan), np.full((T, n, 3, 3), np.nan)
        for c, ts in groups:
            a, b = uv[ts].reshape(-1, 2), z[ts].reshape(-1, 1)
            fn = estimator(name, c)
            Xh = fn(a, b)
            err[ts] = (Xh - np.tile(X, (len(ts), 1))).reshape(len(ts), n, 3)
            if name in ("corrected", "corrected_psi0"):
                Ct = unc.cov_backprojection(
                    c, a, "z", b[:, 0], sigma, ks, psi_zero=name == "corrected_psi0"
                )
            else:
                Ct = unc.cov_per_point_numerical(fn, [a, b], [sigma, ks])
            C[ts] = Ct.reshape(len(ts), n, 3, 3)
        reason = f"{name}: degenerate point (ray parallel to or behind the plane)"
        rec.add(f"{name}/propagated", "seam", err, C, reason)
        rec.add(f"{name}/crlb", "seam", err, crlb, reason)


#: The hand-eye method whose mount the hand-eye target uses (OpenCV's CALIB_HAND_EYE_PARK).
HANDEYE_METHOD = "PARK"


def _handeye_module():
    from eyebench.study import handeye

    return handeye


def _handeye_pose(K, dist, mount, G, uv, h, X, sigma, ks, sd, cov_mount=None):
    """One measurement pose: seam error (N, 3) and the predicted covariances (N, 3, 3).

    ``(error, measurement only, + intrinsics)``, and with ``cov_mount`` (6, 6) (the mount's left
    perturbation, rotation vector rad then mm, :attr:`eyebench.handeye.refine.RefinedHandEye
    .cov_mount`) a fourth: + the mount's covariance, propagated by central differences.
    """
    from scipy.spatial.transform import Rotation

    from eyebench.handeye import estimated_camera, locate_seam

    f = scenes.HAND_INTRINSICS.f
    Xh, _ = locate_seam(K, dist, mount, G, uv, h, "corrected", f)
    cam = estimated_camera(K, mount, G, f)
    c_meas = unc.cov_backprojection(cam, uv, "z", np.full(uv.shape[0], h), sigma, ks)

    def seam(k4):
        Kp = K.copy()
        Kp[0, 0], Kp[1, 1], Kp[0, 2], Kp[1, 2] = k4
        return locate_seam(Kp, dist, mount, G, uv, h, "corrected", f)[0]

    # the intrinsics are shared by every point: the Jacobian of the seam in (fx, fy, cx, cy) by
    # central differences, propagating OpenCV's standard deviations (no correlations reported)
    k4 = np.array([K[0, 0], K[1, 1], K[0, 2], K[1, 2]])
    step = unc.NUMERICAL_STEP_PX
    J = np.stack([(seam(k4 + d) - seam(k4 - d)) / (2 * step) for d in step * np.eye(4)], axis=-1)
    c_cal = c_meas + np.einsum("nik,k,njk->nij", J, sd**2, J)
    if cov_mount is None:
        return Xh - X, c_meas, c_cal

    def seam_at(p):
        M = mount.copy()
        M[:3, :3] = Rotation.from_rotvec(p[:3]).as_matrix() @ mount[:3, :3]
        M[:3, 3] = mount[:3, 3] + p[3:]
        return locate_seam(K, dist, M, G, uv, h, "corrected", f)[0]

    # steps: 1e-6 rad and 1e-3 mm, far below the mount's standard deviations and far above
    # rounding; the seam is smooth in both
    steps = np.array([1e-6] * 3 + [1e-3] * 3)
    Jm = np.stack(
        [(seam_at(d) - seam_at(-d)) / (2 * d[k]) for k, d in enumerate(np.diag(steps))], axis=-1
    )
    c_mount = c_cal + np.einsum("nik,kl,njl->nij", Jm, np.asarray(cov_mount), Jm)
    return Xh - X, c_meas, c_cal, c_mount


def _handeye(section, cond, T, rng, rec: _Recorder) -> None:
    from eyebench.handeye.refine import refined_label

    he = _handeye_module()
    refined = refined_label(HANDEYE_METHOD)
    he_section = {"camera": "legacy_hand", **section["handeye_setup"], "nominal": {}}
    he_cond = he.Condition(
        calib_sigma_px=float(cond["calib_sigma_px"]),
        meas_sigma_px=float(cond["meas_sigma_px"]),
        joint_sigma=deg(cond["joint_sigma_deg"]),
        n_poses=int(round(cond["n_poses"])),
        rot_spread=deg(cond["rot_spread_deg"]),
        jitter_mm=float(cond["jitter_mm"]),
        known_error_mm=float(cond["known_error_mm"]),
        psi=deg(cond["psi_deg"]),
    )
    n = int(he_section["n_meas_poses"]) * int(he_section["n_points"])
    sigma, ks = he_cond.meas_sigma_px, he_cond.known_error_mm
    err = np.full((T, n, 3), np.nan)
    C_meas, C_cal = np.full((T, n, 3, 3), np.nan), np.full((T, n, 3, 3), np.nan)
    err_ref, C_ref = np.full((T, n, 3), np.nan), np.full((T, n, 3, 3), np.nan)
    reasons, reasons_ref = [""] * T, [""] * T
    for t in range(T):
        trial = he.run_trial(he_section, he_cond, rng, (HANDEYE_METHOD, refined))
        est = trial.estimates.get(HANDEYE_METHOD)
        if trial.calibration is None or isinstance(est, str):
            reasons[t] = trial.calib_failure or str(est)
            continue
        K, dist, mount = trial.calibration.K, trial.calibration.dist, est.cam2flange
        sd = np.asarray(trial.calibration.result.std_intrinsics[:4])
        meas = trial.measurement
        parts = [
            _handeye_pose(
                K, dist, mount, meas.flange2base_meas[p], meas.uv_meas[p],
                meas.height_meas[p], meas.points[p], sigma, ks, sd,
            )
            for p in range(meas.points.shape[0])
        ]  # fmt: skip
        e, cm, cc = (np.concatenate([part[j] for part in parts]) for j in range(3))
        err[t], C_meas[t], C_cal[t] = e, cm, cc
        ref = trial.estimates.get(refined)
        if isinstance(ref, str) or ref is None:
            reasons_ref[t] = str(ref)
            continue
        parts = [
            _handeye_pose(
                K, dist, ref.cam2flange, meas.flange2base_meas[p], meas.uv_meas[p],
                meas.height_meas[p], meas.points[p], sigma, ks, sd, ref.cov_mount,
            )
            for p in range(meas.points.shape[0])
        ]  # fmt: skip
        err_ref[t] = np.concatenate([part[0] for part in parts])
        C_ref[t] = np.concatenate([part[3] for part in parts])
    reason = reasons
    label = HANDEYE_METHOD.lower()
    rec.add(f"{label}/measurement", "seam", err, C_meas, reason)
    rec.add(f"{label}/calibration", "seam", err, C_cal, reason)
    rec.add(
        f"reproj_{label}/refined",
        "seam",
        err_ref,
        C_ref,
        [a or b for a, b in zip(reasons, reasons_ref, strict=True)],
    )


RUNNERS = {
    "triangulation": _triangulation,
    "dlt": _dlt,
    "locate": _locate,
    "eye_in_hand": _eye_in_hand,
    "handeye": _handeye,
}


def run_rows(
    config: Mapping, sweep: str, x: float, chunk: int, n_trials: int, rng: np.random.Generator
) -> Rows:
    """Run ``n_trials`` trials of one target at one sweep point (the study contract)."""
    target, cond = condition(config, sweep, x)
    run = selected_methods(config, METHOD_LABELS) & frozenset(LABELS[target])
    rec = _Recorder(run)
    if target == "handeye":
        # a hand-eye trial is a full calibration (~50 ms): the target runs fewer trials
        chunks = int(config.get("chunks", 1))
        n_trials = min(int(n_trials), -(-int(config["handeye_trials"]) // chunks))
    if run:
        RUNNERS[target](config, cond, int(n_trials), rng, rec)
    rows = Rows(STUDY, sweep, x, chunk, first_trial(config, chunk))
    if not rec.items:
        raise ValueError(f"{sweep}: none of the selected methods runs on target {target!r}")
    return rec.fill(rows)


def run_chunk(
    config: Mapping, sweep: str, x: float, chunk: int, n_trials: int, rng: np.random.Generator
) -> pd.DataFrame:
    """:func:`run_rows` as a tidy frame (the study contract, :mod:`eyebench.study.registry`)."""
    return run_rows(config, sweep, x, chunk, n_trials, rng).frame()


# ------------------------------------------------------------------------------- summary

#: The predicted region whose coverage is counted.
REGION_LEVEL = 0.95
#: An error bar is trusted where its 95 % region covers between COVERAGE_MIN and COVERAGE_MAX of
#: the trials (errors outside it at most twice as often as it claims, and the region not so
#: large that it covers 99 %: for 2 or 3 dof that is about 20 % too large in every axis) ...
COVERAGE_MIN = 0.90
COVERAGE_MAX = 0.99
#: ... and the predicted major sqrt-eigenvalue matches the Monte-Carlo one (median over the
#: points) within this fraction (the tolerance of mrcal's own uncertainty tests, about 20 %),
#: plus two Monte-Carlo standard errors ``2 / sqrt(2 T)`` (T trials).
RATIO_TOL = 0.2
#: The major axis's direction is compared only where the predicted ellipse is this elongated.
MIN_ANISOTROPY = 1.5
SUMMARY_COLUMNS = [
    "study",
    "target",
    "parameter",
    "sweep",
    "x",
    "method",
    "variant",
    "quantity",
    "unit",
    "predicted",
    "empirical",
    "ratio",
    "ratio_min",
    "ratio_max",
    "axis_deg",
    "coverage_95",
    "coverage_lo",
    "coverage_hi",
    "mean_nees_over_dof",
    "dof",
    "n_trials",
    "n_points",
    "failure_rate",
    "top_reason",
    "verdict",
]


def _arrays(g: pd.DataFrame) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]:
    """Errors (T, N, k), covariances (T, N, k, k), failed (T,) and reasons of one group."""

    # a group has few distinct metrics "<quantity>:<point>:<e|c><j>[<m>]" over many rows: each
    # is parsed once, then indexed by the rows' codes (parsing every row's string, or looping
    # over the rows, cost most of the table's time)
    codes, names = g["metric"].factorize()
    parts = [name.split(":") for name in names]
    kinds = [p[2] for p in parts]
    point = np.array([int(p[1]) for p in parts])[codes]
    trials = np.sort(g["trial"].unique())
    t_index = np.searchsorted(trials, g["trial"].to_numpy())
    N = int(point.max()) + 1
    k = int(max(int(c[1]) for c in kinds if c[0] == "e")) + 1
    E = np.full((trials.size, N, k), np.nan)
    C = np.full((trials.size, N, k, k), np.nan)
    value = g["value"].to_numpy()
    e = np.array([c.startswith("e") for c in kinds], dtype=bool)[codes]
    j = np.array([int(c[1]) for c in kinds])[codes]
    m = np.array([int(c[2]) if c[0] == "c" else 0 for c in kinds])[codes]
    E[t_index[e], point[e], j[e]] = value[e]
    c = ~e
    C[t_index[c], point[c], j[c], m[c]] = value[c]
    C[t_index[c], point[c], m[c], j[c]] = value[c]
    failed = np.zeros(trials.size, bool)
    np.logical_or.at(failed, t_index, g["failed"].to_numpy())
    reasons = g.loc[g["failed"], "reason"].tolist()
    return E, C, failed, reasons


def verdict(row: Mapping) -> str:
    """``trusted``, ``overconfident``, ``conservative``, ``wrong shape`` or ``undefined``."""
    cov = row["coverage_95"]
    if not np.isfinite(cov):
        return "undefined"
    if cov < COVERAGE_MIN:
        return "overconfident"
    if cov > COVERAGE_MAX:
        return "conservative"
    # the Monte-Carlo standard error of an empirical sqrt-eigenvalue is about 1 / sqrt(2 T):
    # the tolerance widens by two of them, so that few trials do not condemn an error bar
    tol = RATIO_TOL + 2.0 / np.sqrt(2.0 * max(int(row["n_trials"]), 1))
    if not abs(row["ratio"] - 1.0) <= tol:
        return "wrong shape"
    return "trusted"


def summarize_group(E, C, failed, rng, n_boot: int, level: float) -> dict:
    """Coverage and spread comparison of one (sweep point, method, prediction, quantity)."""

    ok = ~failed
    E, C = E[ok], C[ok]
    out = {"n_trials": int(ok.sum()), "n_points": int(E.shape[1])}
    out["failure_rate"] = float(failed.mean()) if failed.size else np.nan
    v, d = unc.nees(E, C)
    c = unc.coverage(v, d, rng, REGION_LEVEL, n_boot, level)
    out.update(
        coverage_95=c.coverage,
        coverage_lo=c.lo,
        coverage_hi=c.hi,
        mean_nees_over_dof=c.mean_nees_over_dof,
        dof=float(np.median(d)) if d.size else np.nan,
    )
    pred, emp, ratios, majors, axes = [], [], [], [], []
    for i in range(E.shape[1]):
        if E.shape[0] < 2:
            break
        # the typical prediction: the elementwise median over the trials (a user's own
        # covariance varies from trial to trial, and a near-singular trial would dominate a mean)
        cmp = unc.compare_spread(E[:, i], np.median(C[:, i], axis=0))
        kept = cmp.predicted > 1e-6 * cmp.predicted[0]
        pred.append(cmp.predicted[0])
        emp.append(cmp.empirical[0])
        majors.append(cmp.ratio[0])
        ratios.extend(cmp.ratio[kept].tolist())
        if cmp.anisotropy > MIN_ANISOTROPY:
            axes.append(cmp.major_axis_deg)
    nan = np.nan
    out.update(
        predicted=float(np.median(pred)) if pred else nan,
        empirical=float(np.median(emp)) if emp else nan,
        ratio=float(np.median(majors)) if majors else nan,
        ratio_min=float(np.min(ratios)) if ratios else nan,
        ratio_max=float(np.max(ratios)) if ratios else nan,
        axis_deg=float(np.max(axes)) if axes else nan,
    )
    return out


def summarize(df: pd.DataFrame, n_boot: int, level: float, base_seed: int) -> pd.DataFrame:
    """The table ``results/tables/uncertainty.csv`` from the study's tidy rows.

    One row per (sweep, x, estimator, prediction, quantity), with ``study`` the study's name,
    ``target`` and ``parameter`` the two parts of the sweep's name and ``variant`` the
    prediction (as in the tidy rows):
    ``predicted`` / ``empirical`` the median over the points of the major sqrt-eigenvalue of the
    typical predicted covariance (elementwise median over the trials) and of the Monte-Carlo
    second moment about the truth (units of the quantity), ``ratio`` the median over the points
    of empirical over predicted major sqrt-eigenvalue, ``ratio_min`` / ``ratio_max`` the
    extremes over every point and axis,
    ``axis_deg`` the largest angle between predicted and empirical major axes over the points
    whose predicted ellipse is elongated (``MIN_ANISOTROPY``), ``coverage_95`` the fraction of
    (trial, point) cases inside the predicted 95 % region with its percentile-bootstrap interval
    (trials resampled, ``level``), the mean NEES / dof, and the :func:`verdict`.

    Parameters
    ----------
    df : pandas.DataFrame
        Tidy rows of the study.
    n_boot : int
    level : float
        Level of the bootstrap intervals.
    base_seed : int
        Seeds each group's bootstrap with the group's identity.
    """
    import pandas as pd

    from eyebench.study.seeds import group_seed

    df = df.copy()
    codes, names = df["metric"].factorize()  # each distinct metric split once, not every row
    quantities = np.array([name.split(":", 1)[0] for name in names], dtype=object)
    df["quantity"] = pd.Series(quantities[codes], index=df.index, dtype=df["metric"].dtype)
    out = []
    keys = ["sweep", "x", "method", "variant", "quantity"]
    for key, g in df.groupby(keys, sort=True):
        sweep, x, method, pred, quantity = key
        target, param = split_sweep(sweep)
        rng = np.random.default_rng(group_seed(int(base_seed), "uncertainty", *key))
        E, C, failed, reasons = _arrays(g)
        row = {
            "study": STUDY,
            "target": target,
            "parameter": param,
            "sweep": sweep,
            "x": float(x),
            "method": method,
            "variant": pred,
            "quantity": quantity,
            "unit": UNITS.get(quantity, ""),
            **summarize_group(E, C, failed, rng, int(n_boot), float(level)),
        }
        row["top_reason"] = pd.Series(reasons).value_counts().index[0] if reasons else ""
        row["verdict"] = verdict(row)
        out.append(row)
    return pd.DataFrame(out, columns=SUMMARY_COLUMNS)


# ------------------------------------------------------------------------------- figures

#: Colour per estimator, line style per prediction, in the uncertainty figures.
ESTIMATOR_COLOR = {
    "paper": "#d62728",
    "corrected": "#ff7f0e",
    "corrected_psi0": "#9467bd",
    "printed": "#8b0000",
    "opencv": "#1f77b4",
    "midpoint": "#e377c2",
    "optimal": "#17becf",
    "gold": "#8c564b",
    "true": "#7f7f7f",
    "park": "#2ca02c",
    "reproj_park": "#bcbd22",
}
PREDICTION_STYLE = {
    "propagated": ("-", "o"),
    "crlb": ("--", "s"),
    "sigma_hat": (":", "v"),
    "opencv_std": ("-", "^"),
    "measurement": ("-", "o"),
    "calibration": ("--", "D"),
    "refined": ("-.", "P"),
}
PREDICTION_LABEL = {
    "propagated": "own Jacobian at the estimate",
    "crlb": "Cramer-Rao bound",
    "sigma_hat": "own Jacobian, sigma from residuals",
    "opencv_std": "calibrateCameraExtended std",
    "measurement": "measurement noise only",
    "calibration": "+ intrinsics' std",
    "refined": "+ intrinsics' std + refined mount's covariance",
}
#: Markers of the quantities that share a panel.
QUANTITY_MARKER = {"fx": "^", "fy": "v", "cx": "<", "cy": ">"}
#: Quantities drawn in one panel (OpenCV's four intrinsics).
PANEL = {"fx": "intrinsics", "fy": "intrinsics", "cx": "intrinsics", "cy": "intrinsics"}
QUANTITY_LABEL = {
    "point": "triangulated point",
    "reproj": "held-out reprojection",
    "located": "located point",
    "seam": "seam point",
    "intrinsics": "OpenCV intrinsics",
}
SWEEP_TITLE = {
    "convergence_deg": ("convergence angle", "deg"),
    "sigma_px": ("pixel noise sigma", "px"),
    "distance_mm": ("working distance", "mm"),
    "n_points": ("calibration points", "count"),
    "origin_depth_mm": ("depth of the world origin", "mm"),
    "known_error_mm": ("known-coordinate error", "mm"),
    "joint_sigma_deg": ("joint-angle noise", "deg"),
    "k1": ("unmodelled radial distortion k1", ""),
    "psi_deg": ("camera roll psi", "deg"),
    "rot_spread_deg": ("rotation spread of the calibration poses", "deg"),
    "n_poses": ("calibration poses", "count"),
}
TARGET_TITLE = {
    "eye_in_hand": "Eye-in-hand",
    "dlt": "Fixed-camera calibration",
    "locate": "One image, z known",
    "triangulation": "Two-camera triangulation",
    "handeye": "Eye-in-hand after hand-eye calibration",
}


def coverage_figure(summary: pd.DataFrame, sweep: str, out) -> None:
    """Coverage of the 95 % region and the sqrt-eigenvalue ratio against one swept parameter.

    Top row: coverage with its bootstrap interval per (estimator, prediction), the trusted band
    [COVERAGE_MIN, COVERAGE_MAX] shaded and 0.95 dashed; bottom row: empirical over predicted
    major sqrt-eigenvalue (median over the points), log scale, the band ``1 +- RATIO_TOL``.
    One column per quantity.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from eyebench.study.tidy import atomic_write

    target, param = split_sweep(sweep)
    s = summary[summary["sweep"] == sweep].copy()
    if s.empty:
        raise ValueError(f"coverage_figure: no rows for sweep {sweep!r}")
    s["panel"] = [PANEL.get(q, q) for q in s["quantity"]]
    panels = list(dict.fromkeys(s["panel"]))
    fig, axes = plt.subplots(
        2,
        len(panels),
        figsize=(max(5.4 * len(panels) + 0.4, 10.0), 8.4),
        squeeze=False,
        sharex="col",
    )
    name, unit = SWEEP_TITLE.get(param, (param, ""))
    handles: dict[str, object] = {}
    for col, panel in enumerate(panels):
        top, bottom = axes[0, col], axes[1, col]
        top.axhspan(COVERAGE_MIN, COVERAGE_MAX, color="#2ca02c", alpha=0.12, linewidth=0)
        top.axhline(REGION_LEVEL, color="black", linestyle="--", linewidth=1)
        bottom.axhspan(1 - RATIO_TOL, 1 + RATIO_TOL, color="#2ca02c", alpha=0.12, linewidth=0)
        bottom.axhline(1.0, color="black", linestyle="--", linewidth=1)
        sub = s[s["panel"] == panel]
        groups = sub.groupby(["method", "variant", "quantity"], sort=False)
        for (method, pred, quantity), g in groups:
            g = g.sort_values("x")
            ls, marker = PREDICTION_STYLE.get(pred, ("-", "o"))
            marker = QUANTITY_MARKER.get(quantity, marker)
            label = f"{method}: {PREDICTION_LABEL.get(pred, pred)}"
            if panel != quantity:
                label += f" ({quantity})"
            kw = dict(
                color=ESTIMATOR_COLOR.get(method, "#333333"),
                linestyle=ls,
                marker=marker,
                markersize=6,
                linewidth=1.6,
                label=label,
            )
            x = g["x"].to_numpy(dtype=float)
            y = g["coverage_95"].to_numpy(dtype=float)
            err = np.vstack([y - g["coverage_lo"], g["coverage_hi"] - y])
            h = top.errorbar(x, y, yerr=np.clip(err, 0, None), capsize=3, **kw)
            bottom.plot(x, g["ratio"].to_numpy(dtype=float), **kw)
            handles.setdefault(label, h)
        top.set_ylim(-0.03, 1.03)
        top.set_title(QUANTITY_LABEL.get(panel, panel))
        top.set_ylabel("coverage of the predicted 95 % region")
        ratio = sub["ratio"].to_numpy(dtype=float)
        ratio = ratio[np.isfinite(ratio) & (ratio > 0)]
        if ratio.size and (ratio.max() > 3 or ratio.min() < 0.33):
            bottom.set_yscale("log")
        bottom.set_ylabel("empirical / predicted sqrt-eigenvalue")
        bottom.set_xlabel(f"{name} ({unit})" if unit else name)
        xs = sub["x"].to_numpy(dtype=float)
        positive = np.abs(xs[xs != 0])
        if positive.size and positive.max() / positive.min() > 30:
            if np.all(xs > 0):
                bottom.set_xscale("log")
            else:
                lin = float(positive.min())
                bottom.set_xscale("symlog", linthresh=lin)
                if np.all(xs >= 0):
                    bottom.set_xlim(-0.3 * lin, 1.3 * xs.max())
    ncol = 2 if len(handles) > 4 else len(handles)
    fig.legend(list(handles.values()), list(handles), loc="lower center", ncol=ncol, frameon=False)
    import textwrap

    title = f"{TARGET_TITLE.get(target, target)}: do the error bars tell the truth? ({name})"
    fig.suptitle("\n".join(textwrap.wrap(title, width=int(14 * fig.get_figwidth()))))
    rows = int(np.ceil(len(handles) / ncol))
    fig.tight_layout(rect=(0, 0.035 * rows, 1, 1))

    def save(tmp):
        fig.savefig(tmp, format="png", dpi=100)

    atomic_write(__import__("pathlib").Path(out), save)
    plt.close(fig)


def figures(summary_csv, sweeps, out_dir) -> None:
    """``<out_dir>/<sweep>.png`` for every sweep of the study (:func:`coverage_figure`)."""
    import os

    import pandas as pd

    summary = pd.read_csv(summary_csv)
    os.makedirs(out_dir, exist_ok=True)
    for sweep in sweeps:
        coverage_figure(summary, sweep, os.path.join(out_dir, f"{sweep}.png"))


# ------------------------------------------------------------------------------ findings


def _cov(r) -> str:
    """A coverage (a fraction in the tables) in percent with its interval: ``93 [91, 95] %``."""
    return fmt_quantity(
        100.0 * r["coverage_95"], "%", 100.0 * r["coverage_lo"], 100.0 * r["coverage_hi"]
    )


def _x(value: float, unit: str) -> str:
    """A sweep value by the one number format, with its unit where the sweep has one."""
    return fmt_x(value, unit) if unit in SWEEP_UNITS else fmt_number(value)


def findings_from_summary(summary: pd.DataFrame) -> list[str]:
    """Sentences saying which error bars can be trusted and where they fail.

    Every number is read from the summary; every judgement is :func:`verdict` against
    COVERAGE_MIN, COVERAGE_MAX and RATIO_TOL. Each sentence is one claim with at most three
    numbers (:mod:`eyebench.study.numbers`): one per (target, swept parameter) for the error
    bars trusted at every point, one per error bar that fails somewhere (its worst point), the
    thresholds, then the overall count.
    """
    out = []
    s = summary.copy()
    s["label"] = s["method"] + "/" + s["variant"] + " (" + s["quantity"] + ")"
    for (target, param), g in s.groupby(["target", "parameter"], sort=False):
        name, unit = SWEEP_TITLE.get(param, (param, ""))
        xs = np.sort(g["x"].unique())
        what = f"{TARGET_TITLE.get(target, target)}, {name}"
        where = f"{what} from {_x(xs.min(), unit)} to {_x(xs.max(), unit)}"
        trusted, failing = [], []
        for label, h in g.groupby("label", sort=True):
            bad = h[h["verdict"] != "trusted"]
            (failing if len(bad) else trusted).append((label, bad))
        if trusted:
            good = g[g["label"].isin([lab for lab, _ in trusted])]
            out.append(
                f"{where}: trusted at every point: {', '.join(lab for lab, _ in trusted)} "
                f"(lowest coverage of the predicted region "
                f"{fmt_percent(good['coverage_95'].min())})."
            )
        else:
            out.append(f"{where}: no error bar is trusted at every point.")
        for label, bad in failing:
            r = bad.loc[(bad["coverage_95"] - REGION_LEVEL).abs().idxmax()]
            verdicts = "/".join(sorted(set(bad["verdict"])))
            at = (
                f"at {_x(r['x'], unit)}"
                if len(bad) == 1
                else f"at {fmt_quantity(len(bad), 'points')} of the sweep, worst at "
                f"{_x(r['x'], unit)}"
            )
            out.append(f"{what}: Not trusted: {label} {verdicts} {at}: coverage {_cov(r)}.")
    out.append(
        f"An error bar is trusted where its 95 % region covers between "
        f"{fmt_percent(COVERAGE_MIN)} and {fmt_percent(COVERAGE_MAX)} of the trials (COVERAGE_MIN, "
        f"COVERAGE_MAX) ..."
    )
    out.append(
        f"... and its major sqrt-eigenvalue matches the Monte-Carlo spread within "
        f"{fmt_percent(RATIO_TOL)} (RATIO_TOL) plus two Monte-Carlo standard errors."
    )
    n, ok = len(s), int((s["verdict"] == "trusted").sum())
    out.append(f"Overall {ok} of {n} (error bar, sweep point) pairs are trusted.")
    return out


# ---------------------------------------------------------------------------- real data

#: Calibrations of the real rig check: name -> (fit, covariance of its parameters).
REAL_RIG_METHODS = {
    "paper": (
        lambda X, uv: paper.dlt_calibrate(X, uv),
        lambda P, X, uv, s: unc.cov_dlt_paper(X, uv, s, P),
    ),
    "gold": (
        lambda X, uv: baselines.dlt_gold_standard(X, uv),
        lambda P, X, uv, s: unc.cov_dlt_gauss_newton(P, X, s),
    ),
}


def heldout_rig(points, uv, folds, rng: np.random.Generator, n_boot: int = 1000) -> pd.DataFrame:
    """Held-out residuals of a real rig against their predicted covariance.

    Per fold, each method calibrates on the other points, estimates sigma from its residuals
    (:func:`eyebench.uncertainty.residual_sigma`), and predicts each held-out point's residual
    ``pi(P_hat, X) - uv`` to have the covariance :func:`eyebench.uncertainty.cov_heldout_residual`
    (calibration propagated plus the point's own noise). Real data has no Monte Carlo; what it
    has is this: the normalised errors (NEES, 2 dof) of the held-out points and their coverage
    of the predicted 95 % region. Where the coverage is low, ``excess`` (the square root of the
    mean NEES over its dof) says by how much the real residuals exceed the prediction.

    Parameters
    ----------
    points : array-like, shape (N, 3), mm
    uv : array-like, shape (N, 2), px
    folds : list of ndarray of int
        The held-out indices of each fold (a partition of ``range(N)``).
    rng : numpy.random.Generator
        For the bootstrap interval of the coverage (points resampled).
    n_boot : int

    Returns
    -------
    pandas.DataFrame
        One row per method: ``method``, ``n``, ``sigma_hat`` (mean over folds, px),
        ``coverage_95``, ``coverage_lo``, ``coverage_hi``, ``mean_nees_over_dof``, ``excess``.
    """
    import pandas as pd

    points, uv = np.asarray(points, dtype=float), np.asarray(uv, dtype=float)
    out = []
    for name, (fit, cov) in REAL_RIG_METHODS.items():
        nees, sig = np.full(points.shape[0], np.nan), []
        for test in folds:
            train = np.setdiff1d(np.arange(points.shape[0]), test)
            P = fit(points[train], uv[train])
            s = unc.residual_sigma(P, points[train], uv[train])
            C = unc.cov_heldout_residual(P, cov(P, points[train], uv[train], s), points[test], s)
            e = baselines._common.project(P, points[test]) - uv[test]
            nees[test] = unc.nees(e, C)[0]
            sig.append(s)
        c = unc.coverage(nees, 2, rng, REGION_LEVEL, n_boot)
        out.append(
            dict(
                method=name,
                n=c.n,
                sigma_hat=float(np.mean(sig)),
                coverage_95=c.coverage,
                coverage_lo=c.lo,
                coverage_hi=c.hi,
                mean_nees_over_dof=c.mean_nees_over_dof,
                excess=float(np.sqrt(c.mean_nees_over_dof)),
            )
        )
    return pd.DataFrame(out)


def findings(inputs) -> list[str]:
    """The study's findings (:class:`eyebench.study.findings.FindingsInput`): see
    :func:`findings_from_summary`."""
    return findings_from_summary(inputs.table.s)


def readable(summary: pd.DataFrame) -> pd.DataFrame:
    """The display version of the summary: coverage with its interval, ratios, verdict."""
    import pandas as pd

    def f3(v):
        return "-" if not np.isfinite(v) else f"{v:.3g}"

    rows = []
    for r in summary.itertuples():
        rows.append(
            {
                "target": r.target,
                "parameter": r.parameter,
                "x": f"{r.x:g}",
                "method": f"{r.method}/{r.variant}",
                "quantity": f"{r.quantity} ({r.unit})" if r.unit else r.quantity,
                "predicted": f3(r.predicted),
                "empirical": f3(r.empirical),
                "ratio": f"{f3(r.ratio)} [{f3(r.ratio_min)}, {f3(r.ratio_max)}]",
                "axis (deg)": f3(r.axis_deg),
                "coverage 95 %": f"{f3(r.coverage_95)} [{f3(r.coverage_lo)}, {f3(r.coverage_hi)}]",
                "NEES/dof": f3(r.mean_nees_over_dof),
                "trials": int(r.n_trials),
                "failed": f"{100 * r.failure_rate:.3g} %",
                "verdict": r.verdict,
            }
        )
    return pd.DataFrame(rows)


def heldout_stereo(data, rng: np.random.Generator, n_boot: int = 1000) -> pd.DataFrame:
    """Held-out stereo pairs: triangulated corners against their predicted covariance.

    Leave one pair out (as the ``real_stereo`` study): both cameras calibrated on the other pairs
    (:func:`eyebench.real.stereo.calibrations`, then ``cv2.stereoCalibrate`` with the intrinsics
    fixed), the held-out pair's pixels undistorted by each camera's model and triangulated by
    the optimal method; the predicted covariance is its Gauss-Newton covariance with sigma per
    coordinate the stereo calibration's RMS over sqrt(2) (the pixel noise only: the
    calibration's own error is not in it). There is no ground truth, but the board is known: the
    error of each corner is its offset from the known grid after the best rigid motion (the fit
    takes 6 of the 3N degrees of freedom, so a correct prediction gives a mean NEES / dof of
    ``1 - 2 / N``, 0.96 for N = 54). Lengths in the board's unit.

    Returns
    -------
    pandas.DataFrame
        One row, the columns of :func:`heldout_rig` (``n`` the corners, ``method`` "optimal").
    """
    import cv2
    import pandas as pd
    from scipy.spatial.transform import Rotation

    from eyebench.real import stereo

    n = data.left.shape[0]
    values, sig = [], []
    for i in range(n):
        train = np.setdiff1d(np.arange(n), [i])
        cl, cr = stereo.calibrations(data, train)
        grid = [data.grid] * len(train)
        rms, *_, R, T, _, _ = cv2.stereoCalibrate(
            grid, list(data.left[train]), list(data.right[train]), cl.K, cl.dist, cr.K,
            cr.dist, data.image_size, flags=cv2.CALIB_FIX_INTRINSIC,
            criteria=stereo.STEREO_CRITERIA,
        )  # fmt: skip
        P1, P2 = cl.K @ np.eye(3, 4), cr.K @ np.column_stack([R, np.ravel(T)])
        u1 = cv2.undistortPoints(data.left[i][:, None], cl.K, cl.dist, P=cl.K)[:, 0]
        u2 = cv2.undistortPoints(data.right[i][:, None], cr.K, cr.dist, P=cr.K)[:, 0]
        X, _ = baselines.triangulate_optimal(P1, P2, u1, u2, errors="mask")
        s = float(rms) / np.sqrt(2.0)
        C = unc.cov_triangulation_gauss_newton(P1, P2, np.nan_to_num(X), s)
        a, b = X - np.nanmean(X, axis=0), data.grid - data.grid.mean(axis=0)
        rot, _ = Rotation.align_vectors(np.nan_to_num(a), b)
        values.append(unc.nees(a - rot.apply(b), C)[0])
        sig.append(s)
    c = unc.coverage(np.array(values), 3, rng, REGION_LEVEL, n_boot)
    return pd.DataFrame(
        [
            dict(
                folds=n,
                method="optimal",
                n=c.n,
                sigma_hat=float(np.mean(sig)),
                coverage_95=c.coverage,
                coverage_lo=c.lo,
                coverage_hi=c.hi,
                mean_nees_over_dof=c.mean_nees_over_dof,
                excess=float(np.sqrt(c.mean_nees_over_dof)),
            )
        ]
    )


#: Central-difference steps of the located corners in the refined mount and board pose (left
#: perturbations, rad then mm): far below their standard deviations on real data (~1e-4 rad,
#: ~0.1 mm) and far above rounding; the located point is smooth in both.
EIH_STEPS = np.array([1e-6] * 3 + [1e-3] * 3 + [1e-6] * 3 + [1e-3] * 3)
#: The eye-in-hand error bars (``method`` of the rows): the pixel noise alone, and the pixel
#: noise plus the refined mount and board pose's Gauss-Newton covariance.
EIH_METHODS = ("reproj_park/pixel", "reproj_park/pixel_mount_board")


def _eih_calibration(data, i: int):
    """What fold ``i`` calibrates (as the ``real_eye_in_hand`` study does): OpenCV's intrinsics
    of the other views and REPROJ(PARK)'s mount and board pose, a
    :class:`eyebench.real.eye_in_hand.FoldCalibration` (its ``reason`` when a step fails)."""
    import cv2
    import pytransform3d.transformations as pt

    from eyebench.handeye.calibrate import calibrate_hand_eye
    from eyebench.handeye.refine import refine_hand_eye
    from eyebench.real import eye_in_hand as eih

    train = [j for j in range(data.n_views) if j != i]
    objs = [data.view_points(j)[0] for j in train]
    imgs = [data.uv[j] for j in train]
    G = data.flange2base
    try:
        calib = baselines.calibrate_opencv(objs, imgs, data.image_size, eih.DISTORTION)
        board2cam = np.array(
            [
                pt.transform_from(cv2.Rodrigues(r)[0], t)
                for r, t in zip(calib.rvecs, calib.tvecs, strict=True)
            ]
        )
        start = calibrate_hand_eye(G[train], board2cam, eih.REFINE_START)
        ref = refine_hand_eye(
            G[train], objs, imgs, calib.K, calib.dist, start, board2cam,
            distortion=eih.DISTORTION,
        )  # fmt: skip
    except (RuntimeError, DegenerateGeometryError, ValueError) as exc:
        return eih.FoldCalibration(i, f"{type(exc).__name__}: {exc}")
    return eih.FoldCalibration(
        i, "", calib.K, calib.dist, float(calib.rms), board2cam, ref.cam2flange, ref.board2base,
        ref.cov,
    )  # fmt: skip


def _eih_fold(data, i: int, fold=None):
    """One held-out view: errors (N, 3) mm, the two predictions (N, 3, 3) mm^2, sigma px.

    ``fold`` is what the fold calibrated (:func:`_eih_calibration`, or the ``real_eye_in_hand``
    study's fold file); None: calibrate here. Returns ``None, reason`` when the fold's
    calibration or refinement failed.
    """
    import pytransform3d.transformations as pt
    from scipy.spatial.transform import Rotation

    from eyebench.baselines.backprojection import undistort_to_normalised
    from eyebench.handeye import estimated_camera
    from eyebench.real import eye_in_hand as eih

    if fold is None:
        fold = _eih_calibration(data, i)
    if not fold.ok:
        return None, fold.reason
    G, f = data.flange2base, data.image_distance_mm
    board2cam, ref = fold.board2cam, fold
    K = fold.K
    meas2board = eih.measurement_frame(eih.board_frame_sign(board2cam))
    obj_i, uv_i = data.view_points(i)
    xy, ok = undistort_to_normalised(K, fold.dist, uv_i)
    if not ok.all():
        return None, f"undistortion did not converge for {int(np.sum(~ok))} corner(s)"
    uv_und = xy @ K[:2, :2].T + K[:2, 2]
    truth = pt.transform(pt.invert_transform(meas2board), pt.vectors_to_points(obj_i))[:, :3]

    def perturbed(T0, p):
        T = T0.copy()
        T[:3, :3] = Rotation.from_rotvec(p[:3]).as_matrix() @ T0[:3, :3]
        T[:3, 3] = T0[:3, 3] + p[3:]
        return T

    def camera(p):
        mount, board2base = perturbed(ref.cam2flange, p[:6]), perturbed(ref.board2base, p[6:])
        flange2meas = pt.invert_transform(board2base @ meas2board) @ G[i]
        return estimated_camera(K, mount, flange2meas, f)

    def located(p):
        return paper.backproject(camera(p), uv_und, "y", 0.0, "corrected")

    p0 = np.zeros(12)
    err = located(p0) - truth
    # sigma per pixel coordinate from the calibration's RMS (a Euclidean RMS per corner)
    sigma = float(fold.rms) / np.sqrt(2.0)
    c_pix = unc.cov_backprojection(camera(p0), uv_und, "y", 0.0, sigma)
    J = np.stack(
        [
            (located(d) - located(-d)) / (2 * h)
            for h, d in zip(EIH_STEPS, np.diag(EIH_STEPS), strict=True)
        ],
        axis=-1,
    )  # (N, 3, 12)
    c_all = c_pix + np.einsum("nik,kl,njl->nij", J, ref.cov, J)
    return (err, c_pix, c_all, sigma), ""


def heldout_eye_in_hand(
    data, rng: np.random.Generator, n_boot: int = 1000, views=None, folds=None
) -> pd.DataFrame:
    """Held-out views of a real eye-in-hand set: located corners against their error bars.

    Leave one view out as the ``real_eye_in_hand`` study (:mod:`eyebench.real.eye_in_hand`):
    OpenCV's calibration (``k1 k2 p1 p2 k3``) of the other views, PARK's mount refined with
    the board pose on their corners' reprojection error (``REPROJ(PARK)``,
    :func:`eyebench.handeye.refine.refine_hand_eye`, intrinsics fixed), then each held-out
    corner's pixel, undistorted by the fold's model, is back-projected through the robot's
    reported pose of that view to the board plane (the corrected ray in the renamed board frame
    of :func:`eyebench.real.eye_in_hand.measurement_frame`, equal to the study's ``opencv``
    variant). The error is the located corner minus its known position on the board; it lies
    in the board plane (2 dof). Two predicted covariances of it:

    - ``reproj_park/pixel``: the pixel noise only,
      :func:`eyebench.uncertainty.cov_backprojection` with sigma per coordinate the fold's
      calibration RMS over sqrt(2) (applied to the undistorted pixels: the undistortion's own
      Jacobian, within a few per cent of 1 on these lenses, is left out);
    - ``reproj_park/pixel_mount_board``: plus the refinement's Gauss-Newton covariance of the
      mount and board pose (12 x 12, :attr:`RefinedHandEye.cov`) propagated by the central-
      difference Jacobian of the located corners in the same left perturbations (steps
      :data:`EIH_STEPS`).

    Neither holds the robot's own pose error of the held-out view, nor the intrinsics' error:
    ``excess`` (sqrt of the mean NEES / dof, the RMS of the whitened error) says by how much the
    real errors exceed the error bar. A fold whose calibration or refinement fails is left out.

    Parameters
    ----------
    data : eyebench.real.eye_in_hand_data.EyeInHandData
    rng : numpy.random.Generator
        For the bootstrap interval of the coverage (held-out views resampled with their
        corners, which share the fold's calibration and the view's robot pose).
    n_boot : int
    views : sequence of int or None
        Held-out views (folds); None: all.
    folds : mapping of int to FoldCalibration, or None
        What each held-out view's fold calibrated (the ``real_eye_in_hand`` study's fold file,
        :func:`eyebench.study.real_eye_in_hand.read_folds`); None: calibrate here (the same
        steps, :func:`_eih_calibration`).

    Returns
    -------
    pandas.DataFrame
        One row per error bar (:data:`EIH_METHODS`): ``folds``, ``method``, ``n`` (corners),
        ``sigma_hat`` (mean over folds, px), ``coverage_95``, ``coverage_lo``, ``coverage_hi``,
        ``mean_nees_over_dof``, ``excess``, and ``rms_error_mm`` and ``rms_predicted_mm`` (RMS
        over corners of the error's length and of the square root of the predicted
        covariance's trace).
    """
    import pandas as pd

    from eyebench.real.eye_in_hand_data import EyeInHandData

    if not isinstance(data, EyeInHandData):
        raise ValueError(f"data: expected an EyeInHandData, got {type(data).__name__}")
    views = list(range(data.n_views)) if views is None else [int(v) for v in views]
    bad = [v for v in views if not 0 <= v < data.n_views]
    if bad or not views:
        raise ValueError(
            f"views: expected a non-empty subset of 0 .. {data.n_views - 1}, got {views}"
        )
    width = max(data.view_points(v)[1].shape[0] for v in views)
    nees = np.full((len(EIH_METHODS), len(views), width), np.nan)
    dof = np.zeros((len(EIH_METHODS), len(views), width), dtype=int)
    e2, tr = [[] for _ in EIH_METHODS], [[] for _ in EIH_METHODS]
    sig = []
    if folds is not None and not set(views) <= set(folds):
        raise ValueError(f"folds: no calibration of view(s) {sorted(set(views) - set(folds))}")
    for t, v in enumerate(views):
        res, _ = _eih_fold(data, v, None if folds is None else folds[v])
        if res is None:
            continue
        err, c_pix, c_all, s = res
        sig.append(s)
        for m, C in enumerate((c_pix, c_all)):
            val, d = unc.nees(err, C)
            nees[m, t, : err.shape[0]], dof[m, t, : err.shape[0]] = val, d
            e2[m].append(np.sum(err**2, axis=1))
            tr[m].append(np.trace(C, axis1=1, axis2=2))
    out = []
    for m, name in enumerate(EIH_METHODS):
        c = unc.coverage(nees[m], dof[m], rng, REGION_LEVEL, n_boot)
        have = bool(e2[m])
        out.append(
            dict(
                folds=len(views),
                method=name,
                n=c.n,
                sigma_hat=float(np.mean(sig)) if sig else np.nan,
                coverage_95=c.coverage,
                coverage_lo=c.lo,
                coverage_hi=c.hi,
                mean_nees_over_dof=c.mean_nees_over_dof,
                excess=float(np.sqrt(c.mean_nees_over_dof)),
                rms_error_mm=float(np.sqrt(np.mean(np.concatenate(e2[m])))) if have else np.nan,
                rms_predicted_mm=float(np.sqrt(np.mean(np.concatenate(tr[m])))) if have else np.nan,
            )
        )
    return pd.DataFrame(out)


#: Columns of the real-data table ``results/tables/uncertainty_real.csv``.
REAL_COLUMNS = [
    "dataset",
    "kind",
    "folds",
    "method",
    "n",
    "sigma_hat",
    "coverage_95",
    "coverage_lo",
    "coverage_hi",
    "mean_nees_over_dof",
    "excess",
    "verdict",
]


def run_real_table(
    section: Mapping,
    outputs: Mapping[str, str],
    config: Mapping,
    reads: Mapping[str, str] | None = None,
) -> None:
    """The ``uncertainty_real`` job: held-out residuals of the real rigs against their error bars.

    Every rig of ``config["real_data"]["rig"]`` (validated by :func:`eyebench.real.rig.load_rig`,
    all before anything is written), the folds of the ``real_rig`` study (same k and seed), and
    :func:`heldout_rig`; every stereo set by :func:`heldout_stereo`; every eye-in-hand set of
    ``real_data.eye_in_hand`` by :func:`heldout_eye_in_hand`, over the folds of the
    ``real_eye_in_hand`` study (its ``folds`` setting: all views by default), whose fold
    calibrations it reads from that study's fold file ``reads["folds"]``
    (:func:`eyebench.study.real_eye_in_hand.read_folds`, checked against the data, the folds
    and the code before anything is computed; without it, calibrated here). Writes ``csv``
    (with its checksum), ``provenance`` (hashing the data files, the folds and the bootstrap
    settings) and ``html``.
    """
    import pandas as pd

    from eyebench.real import rig, stereo
    from eyebench.study import real_eye_in_hand
    from eyebench.study.aggregate import to_html
    from eyebench.study.real_fixed import SEED
    from eyebench.study.real_fixed_inputs import data_dirs, input_files
    from eyebench.study.seeds import group_seed
    from eyebench.study.tidy import (
        file_sha256,
        provenance,
        write_checksum,
        write_csv,
        write_json,
        write_text,
    )

    data = [rig.load_rig(d) for d in data_dirs(config, "rig")]
    pairs = [stereo.load_stereo(d) for d in data_dirs(config, "stereo")]
    hands = real_eye_in_hand.load_datasets(config)
    eih_folds = (config.get("real_eye_in_hand") or {}).get("folds")
    calibrated = {}
    if reads and reads.get("folds"):
        calibrated = real_eye_in_hand.read_folds(reads["folds"], hands, eih_folds)
    boot = config.get("bootstrap") or {}
    n_boot = int(boot.get("n_resamples", 1000))
    tables = []
    for d in data:
        folds = rig.rig_folds(len(d.points), rig.K_FOLDS, np.random.default_rng(SEED))
        rng = np.random.default_rng(group_seed(int(config.get("base_seed", 0)), STUDY, d.name))
        t = heldout_rig(d.points, d.uv, folds, rng, n_boot)
        t.insert(0, "dataset", d.name)
        t.insert(1, "kind", "rig")
        t.insert(2, "folds", len(folds))
        tables.append(t)
    for d in pairs:
        rng = np.random.default_rng(group_seed(int(config.get("base_seed", 0)), STUDY, d.name))
        t = heldout_stereo(d, rng, n_boot)
        t.insert(0, "dataset", d.name)
        t.insert(1, "kind", "stereo")
        tables.append(t)
    for d in hands:
        rng = np.random.default_rng(group_seed(int(config.get("base_seed", 0)), STUDY, d.name))
        views = real_eye_in_hand.select_folds(d.n_views, eih_folds)
        t = heldout_eye_in_hand(d, rng, n_boot, views, calibrated.get(d.name))
        t.insert(0, "dataset", d.name)
        t.insert(1, "kind", "eye_in_hand")
        tables.append(t)
    out = pd.concat(tables, ignore_index=True) if tables else pd.DataFrame(columns=REAL_COLUMNS)
    out["verdict"] = [
        "undefined"
        if not np.isfinite(c)
        else "overconfident"
        if c < COVERAGE_MIN
        else "conservative"
        if c > COVERAGE_MAX
        else "trusted"
        for c in out["coverage_95"]
    ]
    out = out[REAL_COLUMNS]
    write_csv(out, outputs["csv"])
    write_checksum(outputs["csv"])
    scope = {
        "real_data": {
            kind: {f: file_sha256(f) for f in input_files(config, kind)}
            for kind in ("rig", "stereo")
        },
        "bootstrap": config.get("bootstrap"),
        "eye_in_hand": {
            "files": {f: file_sha256(f) for f in real_eye_in_hand.input_files(config, check=False)},
            "folds": eih_folds,
        },
    }
    write_json(provenance(scope, code=["eyebench.study.uncertainty"]), outputs["provenance"])
    note = (
        f"Rigs: {rig.K_FOLDS}-fold cross-validation over the points (the folds of real_rig), "
        "sigma_hat from each fold's training residuals, the predicted covariance of each "
        "held-out residual (calibration propagated plus the point's own noise), bootstrap over "
        "points. Stereo: leave one pair out, the optimal method's Gauss-Newton covariance of "
        "each triangulated corner (pixel noise only, sigma from the stereo calibration's RMS) "
        "against its offset from the rigidly fitted known grid, bootstrap over pairs. "
        "Eye-in-hand: leave one view out, REPROJ(PARK)'s mount and board pose, each held-out "
        "corner located on the board plane through the robot's pose against its known "
        "position; error bars: pixel noise only (sigma from the calibration's RMS), and plus "
        "the refinement's mount and board covariance; bootstrap over views. Coverage "
        "of the predicted 95 % region; excess = sqrt(mean NEES / dof)."
    )
    shown = out.copy()
    for col in ("sigma_hat", "coverage_95", "coverage_lo", "coverage_hi", "mean_nees_over_dof"):
        shown[col] = [f"{v:.3g}" for v in shown[col]]
    shown["excess"] = [f"{v:.3g}" for v in shown["excess"]]
    write_text(to_html(shown, "Real rigs: held-out residuals against their error bars", note),
               outputs["html"])  # fmt: skip


def real_findings(inputs) -> list[str]:
    """Findings of ``uncertainty_real`` (the table ``inputs.tables["uncertainty_real"]``).

    Each sentence is one claim with at most three numbers (:mod:`eyebench.study.numbers`); the
    corner counts, folds and sigmas are in the table. Verdicts are the table's (against
    COVERAGE_MIN and COVERAGE_MAX).
    """
    t = inputs.tables["uncertainty_real"]
    out = []
    for r in t[t["kind"] == "stereo"].to_dict("records"):
        out.append(
            f"Real stereo pairs {r['dataset']}, held-out pairs: the optimal triangulation's "
            f"Gauss-Newton 95 % region (pixel noise only) holds {_cov(r)} of the corners' "
            f"offsets from the known board ({r['verdict']})."
        )
        out.append(
            f"The offsets on {r['dataset']} are {fmt_ratio(r['excess'])} the predicted size (sigma "
            f"{fmt_quantity(r['sigma_hat'], 'px')} from the stereo calibration): the part the "
            "pixel noise model leaves out (the calibration's own error, the board's flatness)."
        )
    hands = []  # after the rigs' lines
    for name, g in t[t["kind"] == "eye_in_hand"].groupby("dataset", sort=False):
        rows = g.set_index("method")
        if not set(EIH_METHODS) <= set(rows.index):
            continue
        pix, full = rows.loc[EIH_METHODS[0]], rows.loc[EIH_METHODS[1]]
        held = "hold" if full["coverage_95"] >= COVERAGE_MIN else "do not hold"
        hands.append(
            f"Real eye-in-hand set {name}, held-out views located through the robot's pose "
            f"(REPROJ(PARK)): the error bars {held} on the real robot, the 95 % region of the "
            f"pixel noise plus the refined mount and board pose's covariance covering "
            f"{_cov(full)} of the corners ({full['verdict']}, COVERAGE_MIN "
            f"{fmt_percent(COVERAGE_MIN)})."
        )
        hands.append(
            f"On {name} the errors are {fmt_ratio(full['excess'])} that region's size "
            f"({fmt_ratio(pix['excess'])} that of the pixel noise alone): the part the noise "
            "model leaves out is the robot's own pose error of the held-out view (and the "
            "intrinsics' error)."
        )
    t = t[t["kind"] == "rig"]
    for name, g in t.groupby("dataset", sort=False):
        for r in g.to_dict("records"):
            out.append(
                f"Real rig {name}, held-out points: the predicted 95 % region of a held-out "
                f"residual (calibration propagated plus its own noise) of {r['method']}'s DLT "
                f"covers {_cov(r)} of them ({r['verdict']}; residuals {fmt_ratio(r['excess'])} "
                "the predicted size)."
            )
        out.append(
            f"On rig {name}, sigma is estimated from the same residuals that carry the "
            "unmodelled lens distortion, so the error bar absorbs it (verdicts against "
            "COVERAGE_MIN and COVERAGE_MAX)."
        )
    return out + hands
