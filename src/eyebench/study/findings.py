"""Findings: sentences with their numbers, generated from the tables.

Every number in the findings is read from ``results/tables/<study>.csv`` or another table of a
study (the psi map, the hand-eye error budget, the Zhang tables); none is typed by hand, and
every judgement ("exact", "breaks down", "dominates") is made against a named module-level
threshold. Each study's findings function (:attr:`eyebench.study.registry.Study.findings`)
takes a :class:`FindingsInput`; :func:`findings_rst` puts one section per registered study
together, and :func:`write_findings` also renders it to a self-contained HTML page.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from eyebench.handeye import METHODS
from eyebench.handeye.budget import SOURCE_LABELS
from eyebench.scenes.presets import camera_preset
from eyebench.study import registry
from eyebench.study.aggregate import fmt, read_summary
from eyebench.study.tidy import verify_checksum, write_text

#: Below this RMS error (mm) a method is called exact (rounding only).
EXACT_MM = 1e-6
#: psi = 0 "holds" at a roll where its error is within this factor of the full chain's, and
#: fails where it is above :data:`PSI0_FAILS` times it.
PSI0_HOLDS = 1.1
PSI0_FAILS = 2.0
#: The printed formula is flagged from the lens distance where its error exceeds this many
#: times the corrected one's.
PRINTED_RATIO = 2.0
#: The missing skew "explains nearly all" of the OpenCV-minus-published difference when its
#: shift is more than this share of every difference (fx, fy, u0, v0).
SKEW_EXPLAINS = 0.8
#: Unmodelled lens distortion "matters" where it makes the corrected back-projection's RMSE
#: more than this many times the pinhole lens's, and "hardly matters" below
#: :data:`DISTORTION_HARDLY`.
DISTORTION_MATTERS = 1.5
DISTORTION_HARDLY = 1.1


class Table:
    """Look-ups in one study's summary table."""

    def __init__(self, summary: pd.DataFrame):
        self.s = summary
        self.study = str(summary["study"].iloc[0])

    def xs(self, sweep: str) -> np.ndarray:
        """Sorted sweep values present."""
        return np.sort(self.s.loc[self.s["sweep"] == sweep, "x"].unique())

    def has(self, sweep: str) -> bool:
        return self.xs(sweep).size > 0

    def row(self, sweep: str, x: float, method: str, variant: str = "", metric: str = "err3d_mm"):
        s = self.s
        sel = s[
            (s["sweep"] == sweep)
            & np.isclose(s["x"], x, rtol=1e-12, atol=0)
            & (s["method"] == method)
            & (s["variant"] == variant)
            & (s["metric"] == metric)
        ]
        if len(sel) != 1:
            raise KeyError(f"{self.study}: no unique row {sweep}={x} {method}/{variant} {metric}")
        return sel.iloc[0]

    def rmse(self, *args, **kw) -> float:
        return float(self.row(*args, **kw)["rmse"])

    def ci(self, *args, **kw) -> str:
        """``a mm [lo, hi]`` formatted RMSE with its CI (no unit)."""
        r = self.row(*args, **kw)
        return f"{fmt(r['rmse'])} [{fmt(r['rmse_lo'])}, {fmt(r['rmse_hi'])}]"


@dataclass(frozen=True)
class FindingsInput:
    """What a findings function reads.

    Attributes
    ----------
    table : Table or None
        The study's summary table (None for a table study).
    section : mapping
        The study's config section (``{}`` if it has none).
    tables : mapping of str to pandas.DataFrame
        The other tables its :attr:`~eyebench.study.registry.Study.findings_tables` name.
    """

    table: Table | None
    section: Mapping
    tables: Mapping[str, pd.DataFrame] = field(default_factory=dict)


def _ratio(a: float, b: float) -> str:
    """a / b with 3 decimals below 10, else 3 significant digits."""
    if not (b and np.isfinite(a) and np.isfinite(b)):
        return "-"
    r = a / b
    return f"{r:.3f}" if abs(r) < 10 else fmt(r)


def fx(x: float) -> str:
    """A sweep value as written in the config (up to 6 significant digits)."""
    return f"{x:.6g}"


UNITS = {
    "known_error_mm": "mm",
    "joint_sigma_deg": "deg",
    "k1": "",
    "dist_scale": "",
    "sigma_px": "px",
    "psi_deg": "deg",
    "n_points": "points",
    "convergence_deg": "deg",
}


def coverage_sentence(t: Table, sweep: str, x: float, camera: str, what: str) -> str:
    """How far the points reach in the image (``scene//covered_radius``) at one condition."""
    r = t.row(sweep, x, "scene", metric="covered_radius")
    p = camera_preset(camera)
    intr = p.intrinsics
    return (
        f"Camera {camera} ({intr.width} x {intr.height} pixels, a {p.hfov_deg:.0f}-degree "
        f"horizontal field of view, k1 = {fx(p.dist[0])}): the {what} reach "
        f"{fmt(r['median'])} of the way from the principal point to the farthest image corner "
        f"in the median trial (covered radius; largest {fmt(r['max'])}, 1 = a corner)."
    )


def _has_coverage(t: Table, sweep: str, x: float) -> bool:
    try:
        t.row(sweep, x, "scene", metric="covered_radius")
    except KeyError:
        return False
    return True


def eye_in_hand_findings(inp: FindingsInput) -> list[str]:
    """Eye-in-hand: nominal errors, printed vs corrected, psi = 0 (with the psi map), noise."""
    t, head, psi_map = inp.table, inp.section["headline"], inp.tables.get("psi_map")
    out = []
    sw, x = head["sweep"], float(head["x"])
    c = t.rmse(sw, x, "paper", "corrected")
    p = t.rmse(sw, x, "paper", "printed")
    z = t.rmse(sw, x, "paper", "corrected_psi0")
    o = t.rmse(sw, x, "opencv")
    b = t.rmse(sw, x, "crlb")
    cs = t.rmse(sw, x, "paper", "corrected", metric="err3d_spatial_mm")
    out.append(
        f"Eye-in-hand, nominal condition ({sw} = {fx(x)}): the corrected back-projection has an "
        f"RMS 3D error of {t.ci(sw, x, 'paper', 'corrected')} mm on planar seams "
        f"({fmt(cs)} mm on spatial seams), {_ratio(c, b)} times the Cramer-Rao bound "
        f"({fmt(b)} mm); the OpenCV route gives {t.ci(sw, x, 'opencv')} mm "
        f"({_ratio(o, c)} times the corrected error). The formulas as printed give "
        f"{t.ci(sw, x, 'paper', 'printed')} mm, {_ratio(p, c)} times the corrected error, and "
        f"the psi = 0 simplification (eq. 2-1) gives "
        f"{t.ci(sw, x, 'paper', 'corrected_psi0')} mm ({_ratio(z, c)} times)."
    )
    camera = str(inp.section.get("camera", "kuka_hand"))
    if _has_coverage(t, sw, x):
        out.append(coverage_sentence(t, sw, x, camera, "seam pixels"))
    if t.has("lens_distance_mm"):
        sweep = "lens_distance_mm"
        xs = t.xs(sweep)
        p0, c0 = (t.rmse(sweep, xs[0], "paper", v) for v in ("printed", "corrected"))
        ratios = [
            t.rmse(sweep, d, "paper", "printed") / t.rmse(sweep, d, "paper", "corrected")
            for d in xs
        ]
        bad = [d for d, r in zip(xs, ratios, strict=True) if r > PRINTED_RATIO]
        first_bad = (
            f"it exceeds {PRINTED_RATIO:g} times the corrected error from a lens distance of "
            f"{fx(bad[0])} mm on"
            if bad
            else f"it stays within {PRINTED_RATIO:g} times the corrected error over the whole sweep"
        )
        pmax = t.rmse(sweep, xs[-1], "paper", "printed")
        cmax = t.rmse(sweep, xs[-1], "paper", "corrected")
        printed = {d: t.rmse(sweep, d, "paper", "printed") for d in xs}
        d_peak = max(printed, key=printed.get)
        nonzero = [d for d in xs if d > 0]
        near = (
            f" (already {fmt(printed[nonzero[0]])} mm at {fx(nonzero[0])} mm: the image plane is "
            f"only f from the lens, so a lens offset tilts the printed line by about offset / f)"
            if nonzero
            else ""
        )
        out.append(
            f"The printed formula holds only when the lens sits at the base origin: at a lens "
            f"distance of {fx(xs[0])} mm printed and corrected give {fmt(p0)} and {fmt(c0)} mm; "
            f"{first_bad}{near}; the printed error peaks at {fmt(printed[d_peak])} mm at "
            f"{fx(d_peak)} mm, and at {fx(xs[-1])} mm it is {fmt(pmax)} mm against "
            f"{fmt(cmax)} mm corrected ({_ratio(pmax, cmax)} times)."
        )
    if t.has("psi_deg"):
        xs = t.xs("psi_deg")
        parts = ", ".join(
            f"{fmt(t.rmse('psi_deg', a, 'paper', 'corrected_psi0'))} mm at psi = {fx(a)} deg"
            for a in xs
        )
        cpsi = t.rmse("psi_deg", xs[-1], "paper", "corrected")
        ratio = {
            a: t.rmse("psi_deg", a, "paper", "corrected_psi0")
            / t.rmse("psi_deg", a, "paper", "corrected")
            for a in xs
        }
        holds = [a for a in xs if ratio[a] <= PSI0_HOLDS]
        fails = [a for a in xs if ratio[a] > PSI0_FAILS]
        if fails and holds and max(holds) < min(fails):
            verdict = (
                f"within {PSI0_HOLDS:g} times the full chain's error up to psi = "
                f"{fx(max(holds))} deg and more than {PSI0_FAILS:g} times it from "
                f"{fx(min(fails))} deg: the paper's 'without loss of generality' holds only for "
                "a camera that is not rolled"
            )
        elif not fails:
            verdict = f"never more than {PSI0_FAILS:g} times the full chain's error over the sweep"
        else:
            verdict = (
                f"more than {PSI0_FAILS:g} times the full chain's error at psi = "
                + ", ".join(fx(a) for a in fails)
                + " deg"
            )
        out.append(
            f"Dropping the camera roll (psi = 0, eq. 2-1) gives RMS errors of {parts}, against "
            f"{fmt(cpsi)} mm for the full chain at psi = {fx(xs[-1])} deg: {verdict}."
        )
    if psi_map is not None and len(psi_map):
        out.append(_psi_map_finding(psi_map))
    if t.has("sigma_px") and 0.0 in t.xs("sigma_px"):
        c0, o0 = t.rmse("sigma_px", 0.0, "paper", "corrected"), t.rmse("sigma_px", 0.0, "opencv")
        lens = bool(np.any(camera_preset(camera).dist_array)) and (
            inp.section["nominal"].get("dist_scale", 1.0) != 0.0
            or inp.section["nominal"].get("k1") not in (None, 0.0)
        )
        if max(c0, o0) < EXACT_MM:
            out.append(
                f"Without noise the corrected back-projection and the OpenCV route are exact "
                f"(largest RMS error {fmt(max(c0, o0))} mm, below {EXACT_MM:g} mm), so every "
                "error above comes from the perturbation swept."
            )
        elif o0 < EXACT_MM and lens:
            out.append(
                f"Without noise the OpenCV route, which undistorts, is exact (RMS error "
                f"{fmt(o0)} mm, below {EXACT_MM:g} mm), and the corrected back-projection is "
                f"not: {fmt(c0)} mm, all of it the {camera} lens's distortion, which the "
                "paper's formulas leave in the pixels."
            )
        else:
            out.append(
                f"Without noise the corrected back-projection has an RMS error of {fmt(c0)} mm "
                f"and the OpenCV route {fmt(o0)} mm (exact means below {EXACT_MM:g} mm)."
            )
    for sweep, what in (
        ("known_error_mm", "an error in the known height"),
        ("joint_sigma_deg", "joint-angle noise"),
    ):
        if not t.has(sweep):
            continue
        xs = t.xs(sweep)
        xe = xs[np.argmax(np.abs(xs))]
        ref = xs[np.argmin(np.abs(xs))]
        unit = UNITS.get(sweep, "")
        out.append(
            f"With {what} of {fx(xe)} {unit} (sigma) the corrected back-projection's RMS error is "
            f"{t.ci(sweep, xe, 'paper', 'corrected')} mm, against "
            f"{fmt(t.rmse(sweep, ref, 'paper', 'corrected'))} mm at {fx(ref)}."
        )
    out += _distortion_findings(t, camera)
    return out


def _distortion_findings(t: Table, camera: str) -> list[str]:
    """Unmodelled lens distortion: the dist_scale sweep (real lens vs pinhole) and the k1 sweep."""
    out = []
    k1_own = camera_preset(camera).dist[0]
    if t.has("dist_scale") and 0.0 in t.xs("dist_scale"):
        sweep, xs = "dist_scale", t.xs("dist_scale")
        real = 1.0 if 1.0 in xs else xs[-1]
        c0, c1 = (t.rmse(sweep, a, "paper", "corrected") for a in (0.0, real))
        o1, cmax = t.rmse(sweep, real, "opencv"), t.rmse(sweep, xs[-1], "paper", "corrected")
        ratio = c1 / c0 if c0 > 0 else np.inf
        verdict = (
            f"the paper's missing lens model matters (more than {DISTORTION_MATTERS:g} times "
            "the pinhole error)"
            if ratio > DISTORTION_MATTERS
            else f"unmodelled distortion hardly matters (within {DISTORTION_HARDLY:g} times the "
            "pinhole error)"
            if ratio <= DISTORTION_HARDLY
            else f"unmodelled distortion adds a little (between {DISTORTION_HARDLY:g} and "
            f"{DISTORTION_MATTERS:g} times the pinhole error)"
        )
        out.append(
            f"Lens distortion, which the paper's formulas do not model: through the {camera} "
            f"camera's real lens (dist_scale = {fx(real)} on its k1 k2 p1 p2 k3, k1 = "
            f"{fx(real * k1_own)}) the corrected back-projection's RMS error is "
            f"{t.ci(sweep, real, 'paper', 'corrected')} mm, against "
            f"{t.ci(sweep, 0.0, 'paper', 'corrected')} mm through a pinhole lens "
            f"(dist_scale = 0), {_ratio(c1, c0)} times: {verdict}; the OpenCV route, which "
            f"undistorts, gives {fmt(o1)} mm, and at dist_scale = {fx(xs[-1])} the corrected "
            f"formula gives {fmt(cmax)} mm."
        )
    if t.has("k1"):
        xs = t.xs("k1")
        errs = {a: t.rmse("k1", a, "paper", "corrected") for a in xs}
        worst = max(errs, key=errs.get)
        best = min(errs, key=errs.get)
        out.append(
            f"Over k1 = {fx(xs[0])} to {fx(xs[-1])} (the range of real lenses; the other "
            f"coefficients the {camera} camera's) the corrected back-projection's RMS error runs "
            f"from {fmt(errs[best])} mm at k1 = {fx(best)} to {fmt(errs[worst])} mm at k1 = "
            f"{fx(worst)}; the OpenCV route stays between "
            f"{fmt(min(t.rmse('k1', a, 'opencv') for a in xs))} and "
            f"{fmt(max(t.rmse('k1', a, 'opencv') for a in xs))} mm."
        )
    return out


def _psi_map_finding(psi_map: pd.DataFrame) -> str:
    """Largest and median psi = 0 error per psi, and where on the image its extremes lie."""
    g = psi_map.groupby("psi_deg")["err_mm"]
    mx, md = g.max(), g.median()
    parts = ", ".join(
        f"{fmt(mx[a])} mm (median {fmt(md[a])} mm) at psi = {fx(a)} deg" for a in mx.index
    )
    top = psi_map[psi_map["psi_deg"] == mx.index[-1]]
    lo, hi = top.loc[top["err_mm"].idxmin()], top.loc[top["err_mm"].idxmax()]
    corners = {
        (u, v) for u in (top["u"].min(), top["u"].max()) for v in (top["v"].min(), top["v"].max())
    }
    where = "an image corner" if (hi["u"], hi["v"]) in corners else "not at an image corner"
    name = str(psi_map["camera"].iloc[0]) if "camera" in psi_map else "legacy_hand"
    K = camera_preset(name).intrinsics.K
    cx, cy = K[0, 2], K[1, 2]
    return (
        f"Over the whole image (noise-free map, seam plane 450 mm along the axis) the psi = 0 "
        f"error reaches {parts}. At psi = {fx(mx.index[-1])} deg it is smallest, "
        f"{fmt(lo['err_mm'])} mm, at the grid pixel ({lo['u']:.0f}, {lo['v']:.0f}) (principal "
        f"point ({cx:.0f}, {cy:.0f})) and largest at ({hi['u']:.0f}, {hi['v']:.0f}), {where}."
    )


def dlt_findings(inp: FindingsInput) -> list[str]:
    """Fixed-camera calibration: nominal, point count, a34 = 1 near the principal plane, units."""
    t, head = inp.table, inp.section["headline"]
    out = []
    sw, x = head["sweep"], float(head["x"])
    names = {
        "paper": "the paper's DLT (a34 = 1)",
        "normalized": "the normalised DLT",
        "gold": "the gold standard",
        "opencv": "OpenCV calibrateCamera",
    }
    parts = "; ".join(f"{n} {t.ci(sw, x, m, metric='reproj_px')} px" for m, n in names.items())
    b = t.rmse(sw, x, "crlb", metric="reproj_px")
    eff = ", ".join(f"{m} {_ratio(t.rmse(sw, x, m, metric='reproj_px'), b)}" for m in names)
    below = [m for m in names if t.rmse(sw, x, m, metric="reproj_px") < b]
    if not below:
        note = ""
    elif below == ["opencv"]:
        note = (
            " opencv is below the bound: it fits 10 parameters (zero skew), so the "
            "11-parameter bound does not bind it."
        )
    else:
        note = f" {', '.join(below)} are below the 11-parameter bound."
    out.append(
        f"Fixed-camera calibration, nominal condition ({sw} = {fx(x)}): held-out reprojection "
        f"RMSE {parts}. The 11-parameter bound is {fmt(b)} px; RMSE / bound: {eff}.{note}"
    )
    if _has_coverage(t, sw, x):
        camera = str(inp.section.get("camera", "heikkila_fixed"))
        out.append(coverage_sentence(t, sw, x, camera, "calibration and test points"))
    if t.has("n_points"):
        xs = t.xs("n_points")
        lo, hi = xs[0], xs[-1]
        m = "err3d_mm"
        out.append(
            f"With {fx(lo)} calibration points the paper's DLT locates held-out points (z known) "
            f"with an RMS 3D error of {t.ci('n_points', lo, 'paper', metric=m)} mm (gold standard "
            f"{t.ci('n_points', lo, 'gold', metric=m)} mm); with {fx(hi)} points "
            f"{fmt(t.rmse('n_points', hi, 'paper', metric=m))} mm (gold "
            f"{fmt(t.rmse('n_points', hi, 'gold', metric=m))} mm)."
        )
    if t.has("origin_depth_mm"):
        sweep, m = "origin_depth_mm", "reproj_px"
        xs = t.xs(sweep)
        near = xs[np.argmin(np.abs(xs))]
        r = t.row(sweep, near, "paper", metric=m)
        far = xs[np.argmax(np.abs(xs))]
        text = (
            f"The a34 = 1 normalisation breaks when the world origin lies on the camera's "
            f"principal plane: with the origin at depth {fx(near)} mm the paper's DLT has a "
            f"held-out reprojection RMSE of {t.ci(sweep, near, 'paper', metric=m)} px (normalised "
            f"DLT {fmt(t.rmse(sweep, near, 'normalized', metric=m))} px); the calibration itself "
            f"is flagged as failed in {fmt(100 * r['failure_rate'])} % of the trials, but locating "
            f"the held-out points with it fails (masked by locate_with_known) in "
            f"{fmt(100 * t.row(sweep, near, 'paper', metric='err3d_mm')['failure_rate'])} % and "
            f"gives {t.ci(sweep, near, 'paper', metric='err3d_mm')} mm in the others"
        )
        others = [d for d in xs if d != near and abs(d) < 50]
        if others:
            parts = ", ".join(
                f"{fmt(t.rmse(sweep, d, 'paper', metric=m))} px at {fx(d)} mm" for d in others
            )
            text += f"; near the plane it gives {parts}"
        text += f"; at {fx(far)} mm it is {fmt(t.rmse(sweep, far, 'paper', metric=m))} px."
        worst = []
        for other in ("normalized", "gold", "opencv"):
            vals = {d: t.rmse(sweep, d, other, metric=m) for d in xs}
            d_max = max(vals, key=lambda d: vals[d] if np.isfinite(vals[d]) else -1.0)
            fail = max(float(t.row(sweep, d, other, metric=m)["failure_rate"]) for d in xs)
            worst.append(
                f"{other} at most {fmt(vals[d_max])} px (at {fx(d_max)} mm, "
                f"{_ratio(vals[d_max], vals[far])} times its value at {fx(far)} mm; up to "
                f"{fmt(100 * fail)} % of the calibrations failed)"
            )
        text += " Over the same sweep: " + "; ".join(worst) + "."
        out.append(text)
    if t.has("unit_scale"):
        xs = t.xs("unit_scale")
        parts = ", ".join(
            f"{t.ci('unit_scale', u, 'paper', metric='reproj_px')} px with {fx(u)} world units "
            f"per mm"
            for u in xs
        )
        rows = [t.row("unit_scale", u, "paper", metric="reproj_px") for u in xs]
        overlap = max(r["rmse_lo"] for r in rows) <= min(r["rmse_hi"] for r in rows)
        verdict = (
            "their bootstrap intervals overlap: no effect of the length unit is seen (the a34 = 1 "
            "least squares is invariant to it in exact arithmetic; the sweep points draw "
            "different trials)"
            if overlap
            else "their bootstrap intervals do not overlap: the length unit changes the a34 = 1 "
            "least squares"
        )
        out.append(f"Unit of the coordinates: the paper's DLT gives {parts}; {verdict}.")
    return out


def locate_findings(inp: FindingsInput) -> list[str]:
    """Single-image location with one known coordinate."""
    t, head = inp.table, inp.section["headline"]
    sw, x = head["sweep"], float(head["x"])
    p, g, b = (t.rmse(sw, x, m) for m in ("paper", "gold", "crlb"))
    out = [
        f"Single-image location with z known (section 3.2), nominal ({sw} = {fx(x)}): with the "
        f"paper's DLT the RMS 3D error is {t.ci(sw, x, 'paper')} mm, with a gold-standard P "
        f"{t.ci(sw, x, 'gold')} mm, with the exact P {t.ci(sw, x, 'true')} mm; the bound "
        f"including the calibration error is {fmt(b)} mm (paper {_ratio(p, b)}, gold "
        f"{_ratio(g, b)} times it)."
    ]
    if _has_coverage(t, sw, x):
        camera = str(inp.section.get("camera", "heikkila_fixed"))
        out.append(coverage_sentence(t, sw, x, camera, "calibration and test points"))
    if t.has("known_error_mm"):
        xe = t.xs("known_error_mm")[-1]
        out.append(
            f"An error of {fx(xe)} mm (sigma) in the known coordinate raises it to "
            f"{fmt(t.rmse('known_error_mm', xe, 'paper'))} mm (paper) and "
            f"{fmt(t.rmse('known_error_mm', xe, 'true'))} mm (exact P)."
        )
    return out


def triangulation_findings(inp: FindingsInput) -> list[str]:
    """Two-camera triangulation: nominal and the narrowest convergence."""
    t, head = inp.table, inp.section["headline"]
    sw, x = head["sweep"], float(head["x"])
    names = {
        "paper": "paper (eq. 3-2)",
        "opencv": "cv2.triangulatePoints",
        "midpoint": "midpoint",
        "optimal": "optimal",
    }
    b = t.rmse(sw, x, "crlb")
    parts = "; ".join(
        f"{n} {t.ci(sw, x, m)} mm ({_ratio(t.rmse(sw, x, m), b)} times the bound)"
        for m, n in names.items()
    )
    out = [f"Triangulation, nominal ({sw} = {fx(x)}): {parts}; the bound is {fmt(b)} mm."]
    if _has_coverage(t, sw, x):
        camera = str(inp.section.get("camera", "stereo_left"))
        out.append(
            coverage_sentence(
                t, sw, x, camera, "points (in the image of the two where they reach farther)"
            )
        )
    if t.has("convergence_deg"):
        sweep = "convergence_deg"
        a = t.xs(sweep)[0]
        parts = ", ".join(f"{m} {fmt(t.rmse(sweep, a, m))} mm" for m in names)
        opt = t.rmse(sweep, a, "optimal")
        out.append(
            f"At the narrowest convergence ({fx(a)} deg) the errors grow to {parts} (bound "
            f"{fmt(t.rmse(sweep, a, 'crlb'))} mm): the paper's 4x3 least squares has "
            f"{_ratio(t.rmse(sweep, a, 'paper'), opt)} times the optimal method's RMSE and "
            f"cv2.triangulatePoints {_ratio(t.rmse(sweep, a, 'opencv'), opt)} times."
        )
    return out + _field_triangulation_findings(t, sw, x)


def _field_triangulation_findings(t: Table, sw: str, x: float) -> list[str]:
    """Lee & Civera's and Lindstrom's methods against the optimal one, and mrcal's against ours."""
    s = t.s

    def present(method: str, variant: str = "") -> bool:
        return bool(((s["method"] == method) & (s["variant"] == variant)).any())

    ours = [m for m in ("mid2", "wmid2", "lindstrom") if present(m)]
    if not ours or not present("optimal"):
        return []
    parts = ", ".join(f"{m} {t.ci(sw, x, m)} mm" for m in ours)
    out = [
        f"The field's closed forms at the nominal point: {parts}, against the optimal "
        f"method's {fmt(t.rmse(sw, x, 'optimal'))} mm (Lee & Civera 2019; Lindstrom 2010)."
    ]
    pairs = [m for m in ours if present(f"mrcal/{m}")]
    if pairs:
        key = ["sweep", "x", "metric"]
        rel = []
        for m in pairs:
            a = s[(s["method"] == m) & (s["variant"] == "")].set_index(key)["rmse"]
            b = s[(s["method"] == f"mrcal/{m}") & (s["variant"] == "")].set_index(key)["rmse"]
            a, b = a.align(b, join="inner")
            noisy = a > 1e-9  # zero-noise points are exact up to rounding for both
            r = (np.abs(a - b) / a)[noisy].to_numpy()
            rel.append(float(np.nanmax(r)) if r.size else np.nan)
        out.append(
            "mrcal's own implementations ("
            + ", ".join(f"mrcal/{m}" for m in pairs)
            + ") give the same RMSEs as ours to a relative difference of at most "
            f"{fmt(np.nanmax(rel))} at every noisy sweep point."
        )
    return out


def zhang_findings(inp: FindingsInput) -> list[str]:
    """Real data (Zhang 1998): the OpenCV baseline against the published calibration, the
    share of the difference the missing skew explains, and the paper's DLT on a planar target
    (all computed by the zhang study's job, :mod:`eyebench.study.zhang`)."""
    z = inp.tables["zhang"].set_index("parameter")
    dlt = inp.tables["zhang_dlt"].set_index("method").loc["paper"]
    shares = {k: z.loc[k, "skew_effect"] / z.loc[k, "diff"] for k in ("fx", "fy", "u0", "v0")}
    verdict = (
        f"the missing skew explains nearly all of it (more than {100 * SKEW_EXPLAINS:.0f} % of "
        "each)"
        if min(shares.values()) > SKEW_EXPLAINS
        else "the missing skew explains only part of it"
    )
    eff = z["skew_effect"]
    out = [
        "On Zhang's real data (five views of a planar target, 256 corners each) OpenCV "
        "calibrateCamera with k1, k2 gives fx = "
        f"{z.loc['fx', 'opencv']:.2f} and fy = {z.loc['fy', 'opencv']:.2f} px against the "
        f"published {z.loc['fx', 'published']:.2f} and {z.loc['fy', 'published']:.2f} "
        f"({100 * z.loc['fx', 'rel_diff']:+.3f} % and {100 * z.loc['fy', 'rel_diff']:+.3f} %), "
        f"and the principal point ({z.loc['u0', 'opencv']:.2f}, {z.loc['v0', 'opencv']:.2f}) "
        f"against ({z.loc['u0', 'published']:.2f}, {z.loc['v0', 'published']:.2f}) px "
        f"(reprojection RMS {z.loc['rms', 'opencv']:.3f} px).",
        "OpenCV assumes zero skew; calibrating noise-free pixels of Zhang's published camera "
        f"(skew {z.loc['skew', 'published']:.4g} px) the same way moves fx by "
        f"{eff['fx']:+.3f}, fy by {eff['fy']:+.3f}, u0 by {eff['u0']:+.3f} and v0 by "
        f"{eff['v0']:+.3f} px, i.e. "
        + ", ".join(f"{100 * v:.0f} % of the {k} difference" for k, v in shares.items())
        + f": {verdict}.",
    ]
    if not bool(dlt["failed"]):
        out.append("The paper's DLT did not detect the planar target (unexpected).")
    else:
        out.append(
            "The paper's 11-parameter DLT cannot be run on this target: eyebench raises "
            f'DegenerateGeometryError ("{dlt["reason"]}"). With every point at Z = 0 the third '
            "column of P multiplies zeros, so eq. (3-1) is rank deficient; the paper's method "
            "needs a non-coplanar rig (the fixed-camera studies use a 3D volume)."
        )
    return out


# ---- hand-eye ------------------------------------------------------------------------------------

#: TSAI "fails" at a rotation spread where more than this share of its trials failed.
TSAI_FAILING = 0.5
#: The rotation spread "sets the accuracy" when every method's median rotation error falls by
#: more than this factor from the smallest to the largest spread.
SPREAD_GAIN = 2.0
#: Failures with the fewest poses are named above this share.
FEW_POSES_FAILING = 0.1
#: A method breaks down with views aimed at one point beyond this many times the best
#: translation error, and is restored within :data:`RESTORED` times the best.
BREAKDOWN = 10.0
RESTORED = 3.0
#: Methods failing in this share of the nominal trials or more are left out of the ranking.
RANKED_FAILING = 0.05
#: The printed formula "dominates" the paper's budget above this share.
PRINTED_DOMINATES = 0.99


def handeye_method_summary(summary: pd.DataFrame) -> pd.DataFrame:
    """Median errors and failure rate per (sweep, x, method) of the hand-eye methods.

    Read from the study's summary table (medians over the trials that did not fail, as every
    study's summary).

    Returns
    -------
    pandas.DataFrame
        Columns ``sweep, x, method, n, failure_rate, he_rot_deg, he_trans_mm, seam_mm,
        top_reason``: ``n``, ``failure_rate``, ``top_reason`` of the rotation error,
        ``seam_mm`` the median seam error of the corrected formula with every noise on (in the
        budget sweep its all-noise configuration).
    """
    # the closed forms and their refinements (REPROJ(<method>), eyebench.handeye.refine)
    d = summary[summary["method"].isin(METHODS) | summary["method"].str.startswith("REPROJ(")]
    keys = ["sweep", "x", "method"]

    def pick(metric: str, variant: str = "") -> pd.DataFrame:
        return d[(d["metric"] == metric) & (d["variant"] == variant)].set_index(keys)

    he = pick("he_rot_deg")
    out = he[["n", "failure_rate"]].copy()
    out["he_rot_deg"] = he["median"]
    out["he_trans_mm"] = pick("he_trans_mm")["median"]
    out["seam_mm"] = pick("seam_mm", "corrected")["median"].combine_first(
        pick("budget_mm", "all_noise")["median"]
    )
    out["top_reason"] = he["top_reason"].fillna("")
    return out.reset_index()


def _f(x: float, digits: int = 2) -> str:
    return "n/a" if not np.isfinite(x) else f"{x:.{digits}g}"


def _join(items) -> str:
    return ", ".join(items)


def _nominal_rows(s: pd.DataFrame, nominal: Mapping) -> pd.DataFrame:
    """Summary rows at the nominal condition: the budget sweep, else the nominal sigma point."""
    nom = s[s["sweep"] == "budget"]
    if nom.empty and "calib_sigma_px" in set(s["sweep"]):
        at = np.isclose(s["x"], float(nominal["calib_sigma_px"]))
        nom = s[(s["sweep"] == "calib_sigma_px") & at]
    return nom.set_index("method")


def _spread_lines(s: pd.DataFrame, summary: pd.DataFrame) -> list[str]:
    spread = s[s["sweep"] == "rot_spread_deg"]
    if spread.empty:
        return []
    on_sweep = summary[
        (summary["sweep"] == "rot_spread_deg") & (summary["method"] == "calibration")
    ]
    rms_between = on_sweep[on_sweep["metric"] == "rot_spread_deg"].set_index("x")["median"]
    lines = []
    tsai = spread[spread["method"] == "TSAI"].set_index("x").sort_index()
    failing = tsai.index[tsai["failure_rate"] > TSAI_FAILING]
    if len(failing):
        last = failing.max()
        clean = tsai.index[(tsai.index > last) & (tsai["failure_rate"] == 0.0)]
        text = (
            "OpenCV's TSAI returns R = I, t = 0 without raising (it only logs an error) when the "
            "rotations between the calibration poses are small. Detected and counted as a "
            f"failure, it happened in {100 * tsai.loc[last, 'failure_rate']:.0f} % of the trials "
            f"at a rotation spread of {last:g} deg (median RMS rotation between poses "
            f"{_f(rms_between.get(last, np.nan))} deg)"
        )
        if len(clean):
            first = clean.min()
            text += (
                f" and in none from {first:g} deg (RMS rotation between poses "
                f"{_f(rms_between.get(first, np.nan))} deg)"
            )
        lines.append(text + ".")
    flagged = on_sweep[on_sweep["metric"] == "calib_rms_px"].set_index("x")["failure_rate"]
    if (flagged > 0).any():
        lines.append(
            "Calibration views rotated by little do not determine the intrinsics: the intrinsic "
            "calibration (same views) was flagged or did not converge in "
            + _join(f"{100 * v:.0f} % of the trials at {x:g} deg" for x, v in flagged.items() if v)
            + " of rotation spread, which fails every hand-eye method of those trials."
        )
    others = spread[(spread["method"] != "TSAI") & (spread["failure_rate"] < 1.0)]
    if not others.empty:
        low = others[others["x"] == others["x"].min()].set_index("method")
        high = others[others["x"] == others["x"].max()].set_index("method")
        both = [m for m in low.index if m in high.index]
        gains = [low.loc[m, "he_rot_deg"] / high.loc[m, "he_rot_deg"] for m in both]
        verdict = (
            f"every method's rotation error falls by more than {SPREAD_GAIN:g} times: the rotation "
            "between the poses sets the accuracy"
            if gains and all(np.isfinite(g) and g > SPREAD_GAIN for g in gains)
            else f"not every method's rotation error falls by more than {SPREAD_GAIN:g} times"
        )
        lines.append(
            f"Where the calibration succeeds, the median hand-eye error at {low['x'].iloc[0]:g} "
            f"deg of rotation spread against {high['x'].iloc[0]:g} deg is "
            + _join(
                f"{m} {_f(low.loc[m, 'he_rot_deg'])} -> {_f(high.loc[m, 'he_rot_deg'])} deg, "
                f"{_f(low.loc[m, 'he_trans_mm'])} -> {_f(high.loc[m, 'he_trans_mm'])} mm"
                for m in both
            )
            + f": {verdict}."
        )
    return lines


def _budget_lines(table: pd.DataFrame | None) -> list[str]:
    """The error budget (:func:`eyebench.handeye.budget_table`, read from its table)."""
    if table is None or table.empty:
        return []
    lines = []
    for method in ("PARK", "oracle"):
        b = table[(table["budget"] == "noise") & (table["method"] == method)].set_index("source")
        if b.empty or not np.isfinite(b["share"]).all():
            continue
        lines.append(
            f"Error budget ({method}, corrected formula): RMS seam error "
            f"{_f(b['total_rmse_mm'].iloc[0], 3)} mm with every noise on (root-sum-square of "
            f"the separate sources {_f(b['rss_mm'].iloc[0], 3)} mm); shares "
            + _join(f"{SOURCE_LABELS[k]} {100 * v:.0f} %" for k, v in b["share"].items())
            + f". The largest: {SOURCE_LABELS[b['share'].idxmax()]}."
        )
    psi0 = table[(table["budget"] == "psi0") & (table["method"] == "PARK")].set_index("source")
    if not psi0.empty and np.isfinite(psi0["share"]).all():
        lines.append(
            "With the psi = 0 matrix of eq. (2-1) in the corrected formula (PARK) the RMS seam "
            f"error is {_f(psi0['total_rmse_mm'].iloc[0], 3)} mm, psi = 0 alone "
            f"{_f(psi0.loc['psi_zero', 'rmse_mm'], 3)} mm "
            f"({100 * psi0.loc['psi_zero', 'share']:.0f} % of the budget)."
        )
    paper = table[(table["budget"] == "paper") & (table["method"] == "PARK")].set_index("source")
    if not paper.empty and np.isfinite(paper["share"]).all():
        share = float(paper.loc["printed", "share"])
        verdict = (
            "the calibration errors matter only once the formula is corrected"
            if share > PRINTED_DOMINATES
            else "the calibration errors matter even with the printed formula"
        )
        lines.append(
            "With the paper's own recipe (printed formula, psi = 0) the RMS seam error is "
            f"{_f(paper['total_rmse_mm'].iloc[0], 3)} mm, "
            f"{100 * share:.2f} % of the budget from the printed formula: {verdict}."
        )
    return lines


def handeye_lines(
    summary: pd.DataFrame, nominal: Mapping, budget: pd.DataFrame | None = None
) -> list[str]:
    """The handeye study's findings, one sentence each, with numbers.

    Parameters
    ----------
    summary : pandas.DataFrame
        The study's summary table (:func:`eyebench.study.aggregate.summarize_tidy`).
    nominal : mapping
        The study's nominal condition (config ``handeye.nominal``).
    budget : pandas.DataFrame or None
        Its error budget table (:func:`eyebench.handeye.budget_table`), if it has one.

    Returns
    -------
    list of str
    """
    s = handeye_method_summary(summary)
    lines = []
    nom = _nominal_rows(s, nominal)
    if not nom.empty:
        lines.append(
            f"Hand-eye error at the nominal condition ({nominal['n_poses']:g} poses, rotations "
            f"up to {nominal['rot_spread_deg']:g} deg, {nominal['calib_sigma_px']:g} px corner "
            f"noise, {nominal['joint_sigma_deg']:g} deg joint noise; median rotation / "
            "translation): "
            + _join(
                f"{m} {_f(r['he_rot_deg'])} deg / {_f(r['he_trans_mm'])} mm"
                + (f" ({100 * r['failure_rate']:.0f} % failed)" if r["failure_rate"] > 0 else "")
                for m, r in nom.iterrows()
            )
            + "."
        )
    lines += _spread_lines(s, summary)
    lines += _jitter_lines(s)
    poses = s[s["sweep"] == "n_poses"]
    if not poses.empty:
        few = poses[poses["x"] == poses["x"].min()].set_index("method")
        many = poses[poses["x"] == poses["x"].max()].set_index("method")
        lines.append(
            f"Median hand-eye rotation error with {poses['x'].min():g} poses against "
            f"{poses['x'].max():g}: "
            + _join(
                f"{m} {_f(few.loc[m, 'he_rot_deg'])} -> {_f(many.loc[m, 'he_rot_deg'])} deg"
                + (
                    f" ({100 * few.loc[m, 'failure_rate']:.0f} % failed with {poses['x'].min():g})"
                    if few.loc[m, "failure_rate"] > FEW_POSES_FAILING
                    else ""
                )
                for m in few.index
                if m in many.index
            )
            + "."
        )
    lines += _budget_lines(budget)
    if not nom.empty:
        lines += _which_method_lines(nom, s)
    lines += _axis_cone_lines(s)
    return lines


def _axis_cone_lines(s: pd.DataFrame) -> list[str]:
    """Axis-diversity sweep: from which cone half-angle each method is never refused, and the
    methods refused as parallel within the noise at the narrowest cone (issue 13)."""
    cone = s[s["sweep"] == "axis_cone_deg"]
    if cone.empty:
        return []
    since = {}
    for m, g in cone.groupby("method"):
        g = g.sort_values("x")
        bad = g["x"][g["failure_rate"] > 0]
        later = g["x"] > bad.max() if len(bad) else g["x"] >= g["x"].min()
        since[m] = g["x"][later].min() if later.any() else np.nan
    narrow = cone[cone["x"] == cone["x"].min()].set_index("method")
    parallel = narrow["top_reason"].str.contains("parallel within the measurement noise")
    text = (
        f"Axis diversity: with every calibration rotation about axes within "
        f"{cone['x'].min():g} deg of one direction, "
        + (
            _join(sorted(narrow.index[parallel]))
            + " are refused as not determined beyond the noise (axes parallel within the "
            "measurement noise)"
            if parallel.any()
            else "no method is refused as parallel within the noise"
        )
        + "; no trial fails from a cone of "
        + _join(f"{x:g} deg on for {m}" for m, x in sorted(since.items()) if np.isfinite(x))
    )
    never = sorted(m for m, x in since.items() if not np.isfinite(x))
    text += f"; {', '.join(never)} fail at every cone." if never else "."
    return [text]


def _cause(reason: str, method: str) -> str:
    """The gist of a failure reason: without the exception class, the method, the numbers."""
    text = str(reason).split(": ", 1)[-1]  # drop "RuntimeError: "
    text = text.removeprefix(f"{method}: ")
    for stop in (":", ";", " ("):
        text = text.split(stop, 1)[0]
    return text.strip()


def _jitter_lines(s: pd.DataFrame) -> list[str]:
    """Views aimed at one point (jitter 0) against shifted views: which methods break down.

    A method breaks down when its median translation error is more than :data:`BREAKDOWN`
    times the best method's; it is restored when, at the largest jitter, it is within
    :data:`RESTORED` times the best.
    """
    sweep = s[s["sweep"] == "jitter_mm"]
    jitter = sweep[sweep["x"] == 0.0].set_index("method")
    if jitter.empty:
        return []
    text = (
        "With every calibration view aimed at the board centre from the same distance (jitter 0: "
        "a point fixed in both the camera and the board frame) the median translation error is "
        + _join(f"{m} {_f(r['he_trans_mm'])} mm" for m, r in jitter.iterrows())
    )
    typical = float(np.nanmin(jitter["he_trans_mm"]))
    # refused in most trials (the consistency check of issue 13): broken down, and said so
    rate = jitter["failure_rate"] if "failure_rate" in jitter else pd.Series(0.0, jitter.index)
    refused = sorted(jitter.index[rate > 0.5])
    if refused:
        text += (
            " (refused in more than half of the trials: "
            + _join(
                f"{m} {100 * rate[m]:.0f} %: " + _cause(jitter.loc[m, "top_reason"], m)
                for m in refused
            )
            + ")"
        )
    broken = sorted(set(jitter.index[jitter["he_trans_mm"] > BREAKDOWN * typical]) | set(refused))
    if not broken:
        return [text + ": no method breaks down."]
    why = "refused, or more than ten times" if refused else "more than ten times"
    text += f": {', '.join(broken)} break down ({why} the best method's error)"
    far = sweep[sweep["x"] == sweep["x"].max()].set_index("method")
    if sweep["x"].max() > 0.0:
        typical_far = float(np.nanmin(far["he_trans_mm"]))
        restored = [
            m
            for m in broken
            if m in far.index and far.loc[m, "he_trans_mm"] <= RESTORED * typical_far
        ]
        text += (
            f"; shifting the views by up to {sweep['x'].max():g} mm brings "
            + (", ".join(restored) if restored else "none of them")
            + " back within three times the best"
        )
    return [text + "."]


def _which_method_lines(nom: pd.DataFrame, s: pd.DataFrame) -> list[str]:
    """Ranking by the nominal seam error, ratios to the best, and from which rotation spread
    each method never failed (all computed from the summary)."""
    ranked = nom[(nom["failure_rate"] < RANKED_FAILING) & np.isfinite(nom["seam_mm"])]
    ranked = ranked[ranked.index != "oracle"].sort_values("seam_mm")
    if ranked.empty:
        return []
    best = ranked.index[0]
    text = (
        "Which method: at the nominal condition the median seam error (corrected formula, every "
        "noise on) is "
        + _join(
            f"{m} {_f(r['seam_mm'], 3)} mm ({r['seam_mm'] / ranked['seam_mm'].iloc[0]:.2f}x)"
            for m, r in ranked.iterrows()
        )
        + f", relative to the best, {best}"
    )
    out = nom[(nom["failure_rate"] >= RANKED_FAILING) & (nom.index != "oracle")]
    text += (
        " (left out, failing in 5 % of the trials or more: "
        + _join(f"{m} {100 * r['failure_rate']:.0f} %" for m, r in out.iterrows())
        + ")."
        if not out.empty
        else "."
    )
    spread = s[s["sweep"] == "rot_spread_deg"]
    if not spread.empty:
        since = {}
        for m, g in spread.groupby("method"):
            g = g.sort_values("x")
            bad = g["x"][g["failure_rate"] > 0]
            later = g["x"] > bad.max() if len(bad) else g["x"] >= g["x"].min()
            since[m] = g["x"][later].min() if later.any() else np.nan
        groups: dict[float, list[str]] = {}
        for m, x in since.items():
            groups.setdefault(x, []).append(m)
        parts = [
            f"{', '.join(sorted(ms))} from {x:g} deg on"
            for x, ms in sorted(groups.items(), key=lambda kv: (np.isnan(kv[0]), kv[0]))
            if np.isfinite(x)
        ]
        never = sorted(m for m, x in since.items() if not np.isfinite(x))
        text += " Over the rotation-spread sweep, no trial failed for " + _join(parts)
        text += f"; {', '.join(never)} failed at every spread." if never else "."
    return [text]


def handeye_findings(inp: FindingsInput) -> list[str]:
    """The handeye study's findings (:func:`handeye_lines`), after its camera and lens."""
    out = _handeye_camera_lines(inp)
    return out + handeye_lines(
        inp.table.s, inp.section["nominal"], inp.tables.get("handeye_budget")
    )


def _handeye_camera_lines(inp: FindingsInput) -> list[str]:
    """The hand camera, how far board and seams reach, and the lens's effect on the oracle."""
    t, head = inp.table, inp.section["headline"]
    sw, x = head["sweep"], float(head["x"])
    if not _has_coverage(t, sw, x):
        return []
    camera = str(inp.section.get("camera", "kuka_hand"))
    board = t.row(sw, x, "calibration", metric="covered_radius")
    text = coverage_sentence(t, sw, x, camera, "measured seam pixels")
    text = text[:-1] + (
        f"; the chessboard corners of the calibration views reach {fmt(board['median'])} "
        f"(largest {fmt(board['max'])})."
    )
    out = [text]
    try:
        c, o = (t.row(sw, x, "oracle", v, metric="seam_mm") for v in ("corrected", "opencv"))
    except KeyError:
        return out
    out.append(
        f"With the true calibration (oracle) at the nominal condition ({sw} = {fx(x)}) the "
        f"paper's corrected formula on the raw, distorted pixels has a median seam error of "
        f"{fmt(c['median'])} mm, the OpenCV route, which undistorts, {fmt(o['median'])} mm "
        f"(the corrected formula's error is {_ratio(c['median'], o['median'])} times the "
        "OpenCV route's)."
    )
    return out


def real_eye_in_hand_findings(inp: FindingsInput) -> list[str]:
    """Real data, a camera on a robot's hand: the leave-one-view-out error of every method and
    what each of the paper's simplifications adds, read from the study's summary table, and its
    comparison with the synthetic hand-eye study's summary
    (:func:`eyebench.study.real_eye_in_hand.findings_lines`)."""
    from eyebench.study.real_eye_in_hand import findings_lines

    summary = inp.tables["real_eye_in_hand"].copy()
    summary["variant"] = summary["variant"].fillna("").astype(str)
    handeye = inp.tables.get("handeye_summary")
    if handeye is not None:
        handeye = handeye.copy()
        handeye["variant"] = handeye["variant"].fillna("").astype(str)
    return findings_lines(summary, handeye)


def read_table(path: str | os.PathLike) -> pd.DataFrame:
    """A table a findings function reads: parquet verified against its checksum, or CSV."""
    if os.fspath(path).endswith(".parquet"):
        verify_checksum(path)
        return pd.read_parquet(path)
    return pd.read_csv(path, keep_default_na=False, na_values=[""])


def findings_rst(
    summaries: Mapping[str, str | os.PathLike],
    tables: Mapping[str, str | os.PathLike],
    config: Mapping,
) -> str:
    """The findings as reStructuredText, one section per registered study with findings.

    Parameters
    ----------
    summaries : mapping of str to path-like
        Study name -> its summary table (``results/tables/<study>.csv``), for the Monte-Carlo
        studies.
    tables : mapping of str to path-like
        Table name -> path, for the names in the studies' ``findings_tables``.
    config : mapping
        The experiment config (each study's section).

    When a study's ``methods`` leaves out a method its findings compare, its section says so
    instead of the findings.
    """
    lines = [
        "Findings",
        "========",
        "",
        "Generated from the summary tables; RMSE with 95 % bootstrap intervals in brackets.",
        "",
    ]
    for study in registry.STUDIES:
        if study.findings is None or (study.monte_carlo and study.name not in summaries):
            continue
        table = Table(read_summary(summaries[study.name])) if study.monte_carlo else None
        extra = {k: read_table(tables[k]) for k in study.findings_tables if k in tables}
        if not study.monte_carlo and len(extra) < len(study.findings_tables):
            continue
        section = config.get(study.name, {})
        try:
            found = study.find(FindingsInput(table, section, extra))
        except KeyError as err:
            chosen = section.get("methods")
            if chosen is None:  # every method ran: a missing row is a bug, not a choice
                raise
            found = [
                f"Not generated: {err.args[0]}. This config runs only {', '.join(chosen)} "
                f"(``{study.name}.methods``); these findings compare methods it leaves out."
            ]
        lines += [study.section, "-" * len(study.section), ""]
        lines += [f"- {f}" for f in found] + [""]
    return "\n".join(lines) + "\n"


def write_findings(
    summaries: Mapping[str, str | os.PathLike],
    tables: Mapping[str, str | os.PathLike],
    rst: str | os.PathLike,
    html_path: str | os.PathLike,
    config: Mapping,
) -> str:
    """Write the findings as RST and as a self-contained HTML page; returns the RST."""
    from docutils.core import publish_string

    text = findings_rst(summaries, tables, config)
    write_text(text, rst)
    page = publish_string(
        text, writer_name="html5", settings_overrides={"embed_stylesheet": True, "report_level": 4}
    ).decode("utf-8")
    write_text(page, html_path)
    return text
