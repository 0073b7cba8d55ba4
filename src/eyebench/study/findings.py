"""Findings: sentences with their numbers, generated from the tables.

Every number in the findings is read from ``results/tables/<study>.csv`` or another table of a
study (the psi map, the hand-eye error budget, the Zhang tables); none is typed by hand, and
every judgement ("exact", "breaks down", "dominates") is made against a named module-level
threshold. Each study's findings function (:attr:`eyebench.study.registry.Study.findings`)
takes a :class:`FindingsInput`; :func:`findings_rst` puts one section per registered study
together, and :func:`write_findings` also renders it to a self-contained HTML page.

Each finding is one claim with at most :data:`eyebench.study.numbers.MAX_NUMBERS` numbers
(the rest is in the table its section names), every number written by the one rule of
:mod:`eyebench.study.numbers` (significant digits, unit always).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from eyebench.handeye import METHODS
from eyebench.handeye.budget import SOURCE_LABELS
from eyebench.scenes.presets import camera_preset
from eyebench.study import registry
from eyebench.study.aggregate import read_summary
from eyebench.study.figures import SWEEP_LABEL
from eyebench.study.numbers import (
    MISSING,
    Finding,
    fmt_number,
    fmt_percent,
    fmt_quantity,
    fmt_ratio,
    fmt_x,
)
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

    def ci(self, *args, unit: str = "mm", **kw) -> str:
        """The RMSE with its interval and unit, ``0.163 [0.147, 0.177] mm`` (one number)."""
        r = self.row(*args, **kw)
        return fmt_quantity(r["rmse"], unit, r["rmse_lo"], r["rmse_hi"])

    def q(self, *args, unit: str = "mm", **kw) -> str:
        """The RMSE with its unit, ``0.163 mm``."""
        return fmt_quantity(self.rmse(*args, **kw), unit)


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
    """``a / b`` as a ratio quantity (``3.2 times``); ``—`` if undefined."""
    if not (b and np.isfinite(a) and np.isfinite(b)):
        return MISSING
    return fmt_ratio(a / b)


def at(sweep: str, x: float, study: str = "") -> str:
    """A sweep value as a quantity with its unit, ``0.5 px`` (the figures' axis units)."""
    _, unit = SWEEP_LABEL.get(sweep, (sweep, "1"))
    try:
        return fmt_x(x, unit)
    except ValueError:
        return fmt_number(x)


def cond(sweep: str, x: float) -> str:
    """A condition as a reader says it: ``pixel noise sigma = 0.5 px``."""
    return f"{SWEEP_LABEL.get(sweep, (sweep, ''))[0]} = {at(sweep, x)}"


def coverage_sentence(t: Table, sweep: str, x: float, camera: str, what: str) -> str:
    """How far the points reach in the image (``scene//covered_radius``) at one condition."""
    r = t.row(sweep, x, "scene", metric="covered_radius")
    # the camera's field of view is in docs/conventions.md; findings quote only the tables
    return (
        f"With the {camera} camera the {what} reach {fmt_number(r['median'])} of the way from "
        "the principal point to the farthest image corner in the median trial (covered radius; "
        "1 = a corner)."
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
    out.append(
        f"At the nominal condition ({cond(sw, x)}) the corrected back-projection's RMS "
        f"3D error is {t.ci(sw, x, 'paper', 'corrected')}, "
        f"{_ratio(c, t.rmse(sw, x, 'crlb'))} the Cramér–Rao bound."
    )
    out.append(
        f"The OpenCV route gives {t.ci(sw, x, 'opencv')} there, "
        f"{_ratio(t.rmse(sw, x, 'opencv'), c)} the corrected error; on spatial seams the "
        f"corrected error is {t.q(sw, x, 'paper', 'corrected', metric='err3d_spatial_mm')}."
    )
    out.append(
        f"The formulas as printed, (2-2)–(2-8), give {t.ci(sw, x, 'paper', 'printed')} at the "
        f"nominal condition, {_ratio(t.rmse(sw, x, 'paper', 'printed'), c)} the corrected error."
    )
    out.append(
        f"The ψ = 0 simplification (2-1) gives {t.ci(sw, x, 'paper', 'corrected_psi0')} at the "
        f"nominal condition, {_ratio(t.rmse(sw, x, 'paper', 'corrected_psi0'), c)} the "
        "corrected error."
    )
    camera = str(inp.section.get("camera", "kuka_hand"))
    if _has_coverage(t, sw, x):
        out.append(coverage_sentence(t, sw, x, camera, "seam pixels"))
    if t.has("lens_distance_mm"):
        sweep = "lens_distance_mm"
        xs = t.xs(sweep)
        printed = {d: t.rmse(sweep, d, "paper", "printed") for d in xs}
        ratios = {d: printed[d] / t.rmse(sweep, d, "paper", "corrected") for d in xs}
        bad = [d for d in xs if ratios[d] > PRINTED_RATIO]
        where = "at the base origin" if xs[0] == 0 else f"at a distance of {at(sweep, xs[0])}"
        text = (
            f"The printed formula holds only when the lens sits at the base origin: with the lens "
            f"{where} it gives {fmt_ratio(ratios[xs[0]])} the corrected error"
        )
        if bad:
            text += (
                f", and more than {fmt_ratio(PRINTED_RATIO)} from a lens distance of "
                f"{at(sweep, bad[0])} on"
            )
        out.append(text + ".")
        d_peak = max(printed, key=printed.get)
        out.append(
            f"The printed error peaks at {fmt_quantity(printed[d_peak], 'mm')} (lens distance "
            f"{at(sweep, d_peak)}): the image plane is only f from the lens, so a lens offset "
            "tilts the printed line by about offset / f."
        )
    if t.has("psi_deg"):
        xs = t.xs("psi_deg")
        a = xs[-1]
        out.append(
            f"Dropping the roll (ψ = 0, eq. 2-1) of a camera rolled by {at('psi_deg', a)} gives "
            f"{t.q('psi_deg', a, 'paper', 'corrected_psi0')} against "
            f"{t.q('psi_deg', a, 'paper', 'corrected')} for the full chain."
        )
        ratio = {
            a: t.rmse("psi_deg", a, "paper", "corrected_psi0")
            / t.rmse("psi_deg", a, "paper", "corrected")
            for a in xs
        }
        holds = [a for a in xs if ratio[a] <= PSI0_HOLDS]
        fails = [a for a in xs if ratio[a] > PSI0_FAILS]
        if fails and holds and max(holds) < min(fails):
            where = (  # "up to ψ = 0 deg" would read as a range
                f"only at ψ = {at('psi_deg', holds[0])}"
                if len(holds) == 1
                else f"up to ψ = {at('psi_deg', max(holds))}"
            )
            out.append(
                f"The ψ = 0 error stays within {fmt_ratio(PSI0_HOLDS)} the full chain's {where}."
            )
            verdict = (
                f"It exceeds {fmt_ratio(PSI0_FAILS)} the full chain's error from "
                f"ψ = {at('psi_deg', min(fails))} on: 'without loss of generality' holds only "
                "for a camera that is not rolled."
            )
        elif not fails:
            verdict = (
                f"It never exceeds {fmt_ratio(PSI0_FAILS)} the full chain's error over the sweep."
            )
        else:
            verdict = (
                f"It exceeds {fmt_ratio(PSI0_FAILS)} the full chain's error from "
                f"ψ = {at('psi_deg', min(fails))} on."
            )
        out.append(verdict)
    if psi_map is not None and len(psi_map):
        out += _psi_map_findings(psi_map)
    if t.has("sigma_px") and 0.0 in t.xs("sigma_px"):
        c0, o0 = t.rmse("sigma_px", 0.0, "paper", "corrected"), t.rmse("sigma_px", 0.0, "opencv")
        lens = bool(np.any(camera_preset(camera).dist_array)) and (
            inp.section["nominal"].get("dist_scale", 1.0) != 0.0
            or inp.section["nominal"].get("k1") not in (None, 0.0)
        )
        if max(c0, o0) < EXACT_MM:
            out.append(
                f"Without noise the corrected back-projection and the OpenCV route are exact "
                f"(largest RMS error {fmt_quantity(max(c0, o0), 'mm')}, below "
                f"{fmt_quantity(EXACT_MM, 'mm')}), so every error above comes from the "
                "perturbation swept."
            )
        elif o0 < EXACT_MM and lens:
            out.append(
                f"Without noise the OpenCV route, which undistorts, is exact "
                f"({fmt_quantity(o0, 'mm')}); the corrected back-projection is not: "
                f"{fmt_quantity(c0, 'mm')}, all of it the {camera} lens's distortion, which the "
                "paper's formulas leave in the pixels."
            )
        else:
            out.append(
                f"Without noise the corrected back-projection has an RMS error of "
                f"{fmt_quantity(c0, 'mm')} and the OpenCV route {fmt_quantity(o0, 'mm')} "
                f"(exact means below {fmt_quantity(EXACT_MM, 'mm')})."
            )
    for sweep, what in (
        ("known_error_mm", "an error in the known height of"),
        ("joint_sigma_deg", "joint-angle noise of"),
    ):
        if not t.has(sweep):
            continue
        xs = t.xs(sweep)
        xe = xs[np.argmax(np.abs(xs))]
        ref = xs[np.argmin(np.abs(xs))]
        size = at(sweep, xe) + " (sigma)"
        out.append(
            f"With {what} {size} the corrected back-projection's RMS error is "
            f"{t.ci(sweep, xe, 'paper', 'corrected')}, against "
            f"{t.q(sweep, ref, 'paper', 'corrected')} without it."
        )
    out += _distortion_findings(t, camera)
    return out


def _distortion_findings(t: Table, camera: str) -> list[str]:
    """Unmodelled lens distortion: the dist_scale sweep (real lens vs pinhole) and the k1 sweep."""
    out = []
    if t.has("dist_scale") and 0.0 in t.xs("dist_scale"):
        sweep, xs = "dist_scale", t.xs("dist_scale")
        real = 1.0 if 1.0 in xs else xs[-1]
        c0, c1 = (t.rmse(sweep, a, "paper", "corrected") for a in (0.0, real))
        ratio = c1 / c0 if c0 > 0 else np.inf
        verdict = (
            f"the paper's missing lens model matters (above {fmt_ratio(DISTORTION_MATTERS)} the "
            "pinhole error)"
            if ratio > DISTORTION_MATTERS
            else f"unmodelled distortion hardly matters (within {fmt_ratio(DISTORTION_HARDLY)} "
            "the pinhole error)"
            if ratio <= DISTORTION_HARDLY
            else "unmodelled distortion adds a little"
        )
        out.append(
            f"Through the {camera} camera's real lens the corrected back-projection's RMS error is "
            f"{t.ci(sweep, real, 'paper', 'corrected')}, {_ratio(c1, c0)} its error through a "
            f"pinhole lens: {verdict}."
        )
        out.append(
            f"The OpenCV route, which undistorts, gives {t.q(sweep, real, 'opencv')} through the "
            "same lens."
        )
    if t.has("k1"):
        xs = t.xs("k1")
        errs = {a: t.rmse("k1", a, "paper", "corrected") for a in xs}
        worst = max(errs, key=errs.get)
        out.append(
            f"Over the k1 range of real lenses the corrected back-projection's RMS error peaks at "
            f"{t.q('k1', worst, 'paper', 'corrected')} (k1 = {fmt_number(worst)}), where the "
            f"OpenCV route gives {t.q('k1', worst, 'opencv')}."
        )
    return out


def _psi_map_findings(psi_map: pd.DataFrame) -> list[str]:
    """Largest and median psi = 0 error at the largest psi, and where on the image it lies."""
    g = psi_map.groupby("psi_deg")["err_mm"]
    mx, md = g.max(), g.median()
    a = mx.index[-1]
    top = psi_map[psi_map["psi_deg"] == a]
    lo, hi = top.loc[top["err_mm"].idxmin()], top.loc[top["err_mm"].idxmax()]
    corners = {
        (u, v) for u in (top["u"].min(), top["u"].max()) for v in (top["v"].min(), top["v"].max())
    }
    where = "an image corner" if (hi["u"], hi["v"]) in corners else "not at an image corner"
    return [
        f"Over the whole image (noise-free map; every roll in ``tidy/psi_map.csv``) the ψ = 0 "
        f"error at ψ = {fmt_quantity(a, 'deg')} reaches {fmt_quantity(mx[a], 'mm')} "
        f"(median {fmt_quantity(md[a], 'mm')}).",
        f"At that roll it is smallest, {fmt_quantity(lo['err_mm'], 'mm')}, near the principal "
        f"point and largest at ({hi['u']:.0f}, {hi['v']:.0f}), {where}.",
    ]


def dlt_findings(inp: FindingsInput) -> list[str]:
    """Fixed-camera calibration: nominal, point count, origin on the principal plane, units."""
    t, head = inp.table, inp.section["headline"]
    out = []
    sw, x = head["sweep"], float(head["x"])
    m = "reproj_px"
    p = t.rmse(sw, x, "paper", metric=m)
    b = t.rmse(sw, x, "crlb", metric=m)
    out.append(
        f"At the nominal condition ({cond(sw, x)}) the paper's DLT (a34 = 1) has a held-out "
        f"reprojection RMSE of {t.ci(sw, x, 'paper', metric=m, unit='px')}, {_ratio(p, b)} the "
        "eleven-parameter bound."
    )
    others = {
        "normalized": "normalised DLT",
        "gold": "gold standard",
        "opencv": "OpenCV calibration",
    }
    dev = max(abs(t.rmse(sw, x, k, metric=m) / p - 1.0) for k in others)
    below = [others[k] for k in others if t.rmse(sw, x, k, metric=m) < b]
    note = (
        ""
        if not below
        else " (OpenCV fits ten parameters, zero skew, so the eleven-parameter bound does not "
        "bind it)"
        if below == ["OpenCV calibration"]
        else f" ({', '.join(below)} below the eleven-parameter bound)"
    )
    out.append(
        "The normalised DLT, the gold standard and OpenCV calibrateCamera differ from it by at "
        f"most {fmt_percent(dev)} there{note}."
    )
    if _has_coverage(t, sw, x):
        camera = str(inp.section.get("camera", "heikkila_fixed"))
        out.append(coverage_sentence(t, sw, x, camera, "calibration and test points"))
    if t.has("n_points"):
        xs = t.xs("n_points")
        lo, hi = xs[0], xs[-1]
        e = "err3d_mm"
        out.append(
            f"With {fmt_number(lo)} calibration points the paper's DLT locates held-out points "
            f"(z known) with an RMS 3D error of {t.ci('n_points', lo, 'paper', metric=e)}, "
            f"{_ratio(*(t.rmse('n_points', lo, k, metric=e) for k in ('paper', 'gold')))} the "
            "gold standard's."
        )
        out.append(f"With {at('n_points', hi)} it is {t.q('n_points', hi, 'paper', metric=e)}.")
    if t.has("origin_depth_mm"):
        sweep = "origin_depth_mm"
        xs = t.xs(sweep)
        near = xs[np.argmin(np.abs(xs))]
        far = xs[np.argmax(np.abs(xs))]
        r = t.row(sweep, near, "paper", metric=m)
        loc = t.row(sweep, near, "paper", metric="err3d_mm")
        out.append(
            f"The a34 = 1 normalisation breaks when the world origin lies on the camera's "
            f"principal plane: with the origin at depth {at(sweep, near)} the paper's DLT has a "
            f"held-out reprojection RMSE of {t.ci(sweep, near, 'paper', metric=m, unit='px')}, "
            f"against {t.q(sweep, near, 'normalized', metric=m, unit='px')} for the normalised DLT."
        )
        out.append(
            f"There the calibration is flagged as failed in {fmt_percent(r['failure_rate'])} of "
            f"the trials, but locating held-out points with it fails in "
            f"{fmt_percent(loc['failure_rate'])} and gives "
            f"{fmt_quantity(loc['rmse'], 'mm')} in the others."
        )
        out.append(
            f"Far from the plane (depth {at(sweep, far)}) the paper's DLT is back to "
            f"{t.q(sweep, far, 'paper', metric=m, unit='px')}."
        )
        for other, name in others.items():
            vals = np.array([t.rmse(sweep, d, other, metric=m) for d in xs])
            fail = max(float(t.row(sweep, d, other, metric=m)["failure_rate"]) for d in xs)
            worst = np.nanmax(vals) / t.rmse(sweep, far, other, metric=m)
            out.append(
                f"Over the same sweep the {name} stays within {fmt_ratio(worst)} its error far "
                f"from the plane; up to {fmt_percent(fail)} of its calibrations fail."
            )
    if t.has("unit_scale"):
        xs = t.xs("unit_scale")
        names = {0.001: "metres", 1.0: "millimetres"}
        rows = [t.row("unit_scale", u, "paper", metric=m) for u in xs]
        overlap = max(r["rmse_lo"] for r in rows) <= min(r["rmse_hi"] for r in rows)
        parts = [
            f"{t.ci('unit_scale', u, 'paper', metric=m, unit='px')} in "
            f"{names.get(float(u), 'another unit')}"
            for u in (xs[0], xs[-1])
        ]
        verdict = (
            "their bootstrap intervals overlap: no effect of the length unit is seen (the "
            "a34 = 1 least squares is invariant to it in exact arithmetic; the sweep points draw "
            "different trials)"
            if overlap
            else "their bootstrap intervals do not overlap: the length unit changes the a34 = 1 "
            "least squares"
        )
        out.append(
            f"Unit of the coordinates: the paper's DLT gives {parts[0]} and {parts[1]}; {verdict}."
        )
    return out


def locate_findings(inp: FindingsInput) -> list[str]:
    """One image, one known coordinate: nominal, other calibrations, known-coordinate error."""
    t, head = inp.table, inp.section["headline"]
    sw, x = head["sweep"], float(head["x"])
    p, b = t.rmse(sw, x, "paper"), t.rmse(sw, x, "crlb")
    out = [
        f"At the nominal condition ({cond(sw, x)}) single-image location with z known (§3.2) "
        f"and the paper's DLT has an RMS 3D error of {t.ci(sw, x, 'paper')}, {_ratio(p, b)} "
        "the bound that includes the calibration error.",
        f"With a gold-standard P it is {t.ci(sw, x, 'gold')}, with the exact P "
        f"{t.ci(sw, x, 'true')}.",
    ]
    if _has_coverage(t, sw, x):
        camera = str(inp.section.get("camera", "heikkila_fixed"))
        out.append(coverage_sentence(t, sw, x, camera, "calibration and test points"))
    if t.has("known_error_mm"):
        xe = t.xs("known_error_mm")[-1]
        out.append(
            f"An error of {at('known_error_mm', xe)} (sigma) in the known coordinate raises it "
            f"to {t.q('known_error_mm', xe, 'paper')} (exact P: "
            f"{t.q('known_error_mm', xe, 'true')})."
        )
    return out


def triangulation_findings(inp: FindingsInput) -> list[str]:
    """Two-image triangulation: nominal against the bound, the other methods, convergence."""
    t, head = inp.table, inp.section["headline"]
    sw, x = head["sweep"], float(head["x"])
    p = t.rmse(sw, x, "paper")
    out = [
        f"At the nominal condition ({cond(sw, x)}) the paper's least squares (3-2) has an RMS 3D "
        f"error of {t.ci(sw, x, 'paper')}, {_ratio(p, t.rmse(sw, x, 'crlb'))} the Cramér–Rao "
        "bound."
    ]
    dev = max(abs(t.rmse(sw, x, m) / p - 1.0) for m in ("opencv", "midpoint", "optimal"))
    out.append(
        "cv2.triangulatePoints, the midpoint and the optimal method differ from it by at most "
        f"{fmt_percent(dev)} there."
    )
    if _has_coverage(t, sw, x):
        camera = str(inp.section.get("camera", "stereo_left"))
        out.append(coverage_sentence(t, sw, x, camera, "points"))
    if t.has("convergence_deg"):
        sweep = "convergence_deg"
        a = t.xs(sweep)[0]
        opt = t.rmse(sweep, a, "optimal")
        out.append(
            f"At the narrowest convergence ({at(sweep, a)}) the paper's least squares has "
            f"{_ratio(t.rmse(sweep, a, 'paper'), opt)} the optimal method's RMSE and "
            f"cv2.triangulatePoints {_ratio(t.rmse(sweep, a, 'opencv'), opt)}."
        )
        out.append(
            f"There the optimal method's RMS error is {t.q(sweep, a, 'optimal')} (bound "
            f"{t.q(sweep, a, 'crlb')})."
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
    out = [
        f"At the nominal point {m} (Lee & Civera; Lindstrom) gives {t.ci(sw, x, m)}, "
        f"{_ratio(t.rmse(sw, x, m), t.rmse(sw, x, 'optimal'))} the optimal method's RMSE."
        for m in ours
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
            f"{fmt_percent(np.nanmax(rel))} at every noisy sweep point."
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
        "the missing skew explains nearly all of it"
        if min(shares.values()) > SKEW_EXPLAINS
        else "the missing skew explains only part of it"
    )
    pp = float(np.hypot(z.loc["u0", "diff"], z.loc["v0", "diff"]))
    out = [
        "On Zhang's real data (five views of a planar target) OpenCV calibrateCamera's fx and "
        f"fy differ from the published values by {fmt_percent(z.loc['fx', 'rel_diff'])} and "
        f"{fmt_percent(z.loc['fy', 'rel_diff'])} (every parameter: ``tables/zhang.csv``).",
        f"Its principal point is {fmt_quantity(pp, 'px')} from the published one, with a "
        f"reprojection RMS of {fmt_quantity(z.loc['rms', 'opencv'], 'px')}.",
        "OpenCV assumes zero skew; calibrating noise-free pixels of Zhang's published camera "
        f"(skew {fmt_quantity(z.loc['skew', 'published'], 'px')}) the same way reproduces "
        f"{fmt_percent(min(shares.values()))} to {fmt_percent(max(shares.values()))} of the "
        f"four differences (fx, fy, u0, v0): {verdict}.",
    ]
    if not bool(dlt["failed"]):
        out.append("The paper's DLT did not detect the planar target (unexpected).")
    else:
        out.append(
            "The paper's eleven-parameter DLT cannot be run on this target: eyebench raises "
            "DegenerateGeometryError, because with every point on the target plane the third "
            "column of P multiplies zeros and (3-1) is rank deficient; the paper's method needs a "
            "non-coplanar rig (the fixed-camera studies use a 3D volume)."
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


def _join(items) -> str:
    return ", ".join(items)


def _nominal_rows(s: pd.DataFrame, nominal: Mapping) -> pd.DataFrame:
    """Summary rows at the nominal condition: the budget sweep, else the nominal sigma point."""
    nom = s[s["sweep"] == "budget"]
    if nom.empty and "calib_sigma_px" in set(s["sweep"]):
        at_nominal = np.isclose(s["x"], float(nominal["calib_sigma_px"]))
        nom = s[(s["sweep"] == "calib_sigma_px") & at_nominal]
    return nom.set_index("method")


def _deg(v: float) -> str:
    return fmt_quantity(v, "deg")


def _mm(v: float) -> str:
    return fmt_quantity(v, "mm")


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
        lines.append(
            "OpenCV's TSAI returns R = I, t = 0 without raising (it only logs an error) when the "
            "rotations between the calibration poses are small: detected and counted as a "
            f"failure, it happened in {fmt_percent(tsai.loc[last, 'failure_rate'])} of the trials "
            f"at a rotation spread of {_deg(last)} (median RMS rotation between poses "
            f"{_deg(rms_between.get(last, np.nan))})."
        )
        clean = tsai.index[(tsai.index > last) & (tsai["failure_rate"] == 0.0)]
        if len(clean):
            first = clean.min()
            lines.append(
                f"TSAI fails in none of the trials from a rotation spread of {_deg(first)} on "
                f"(median RMS rotation between poses {_deg(rms_between.get(first, np.nan))})."
            )
    flagged = on_sweep[on_sweep["metric"] == "calib_rms_px"].set_index("x")["failure_rate"]
    if (flagged > 0).any():
        worst = flagged.idxmax()
        lines.append(
            "Calibration views rotated by little do not determine the intrinsics: the intrinsic "
            f"calibration (same views) was flagged or did not converge in up to "
            f"{fmt_percent(flagged.max())} of the trials (at a rotation spread of {_deg(worst)}), "
            "which fails every hand-eye method of those trials."
        )
    others = spread[(spread["method"] != "TSAI") & (spread["failure_rate"] < 1.0)]
    if not others.empty:
        low = others[others["x"] == others["x"].min()].set_index("method")
        high = others[others["x"] == others["x"].max()].set_index("method")
        both = [m for m in low.index if m in high.index]
        gains = [low.loc[m, "he_rot_deg"] / high.loc[m, "he_rot_deg"] for m in both]
        verdict = (
            f"every method's median rotation error falls by more than {fmt_ratio(SPREAD_GAIN)}: "
            "the rotation between the poses sets the accuracy"
            if gains and all(np.isfinite(g) and g > SPREAD_GAIN for g in gains)
            else f"not every method's median rotation error falls by more than "
            f"{fmt_ratio(SPREAD_GAIN)}"
        )
        lines.append(
            f"Where the calibration succeeds, from {_deg(low['x'].iloc[0])} to "
            f"{_deg(high['x'].iloc[0])} of rotation spread {verdict} (every method's errors: "
            "``tables/handeye.csv``)."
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
        top = b["share"].idxmax()
        lines.append(
            f"Error budget ({method}, corrected formula): RMS seam error "
            f"{_mm(b['total_rmse_mm'].iloc[0])} with every noise on (root-sum-square of the "
            f"separate sources {_mm(b['rss_mm'].iloc[0])}); the largest source is "
            f"{SOURCE_LABELS[top]}, {fmt_percent(b.loc[top, 'share'])} (every share: "
            "``tables/handeye_budget.csv``)."
        )
    psi0 = table[(table["budget"] == "psi0") & (table["method"] == "PARK")].set_index("source")
    if not psi0.empty and np.isfinite(psi0["share"]).all():
        lines.append(
            "With the ψ = 0 matrix of (2-1) in the corrected formula (PARK) the RMS seam error is "
            f"{_mm(psi0['total_rmse_mm'].iloc[0])}, the ψ = 0 simplification alone "
            f"{_mm(psi0.loc['psi_zero', 'rmse_mm'])} "
            f"({fmt_percent(psi0.loc['psi_zero', 'share'])} of the budget)."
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
            "With the paper's own recipe (printed formula, ψ = 0) the RMS seam error is "
            f"{_mm(paper['total_rmse_mm'].iloc[0])}, {fmt_percent(share)} of the budget from the "
            f"printed formula: {verdict}."
        )
    return lines


def handeye_lines(
    summary: pd.DataFrame, nominal: Mapping, budget: pd.DataFrame | None = None
) -> list[str]:
    """The handeye study's findings, one sentence each, at most three numbers each.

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
    ok = nom[(nom.index != "oracle") & np.isfinite(nom["he_rot_deg"])] if not nom.empty else nom
    if not ok.empty:
        best = ok["he_rot_deg"].idxmin()
        lines.append(
            f"At the nominal condition ({fmt_quantity(nominal['n_poses'], 'poses')}, rotations up "
            f"to {_deg(nominal['rot_spread_deg'])}) the smallest median hand-eye error is "
            f"{best}'s, {_deg(ok.loc[best, 'he_rot_deg'])} (every method: "
            "``tables/handeye.csv``)."
        )
        lines.append(
            f"{best}'s median translation error there is {_mm(ok.loc[best, 'he_trans_mm'])}; the "
            f"largest median rotation error is {ok['he_rot_deg'].idxmax()}'s, "
            f"{_deg(ok['he_rot_deg'].max())}."
        )
    lines += _spread_lines(s, summary)
    lines += _jitter_lines(s)
    poses = s[s["sweep"] == "n_poses"]
    if not poses.empty:
        few = poses[poses["x"] == poses["x"].min()].set_index("method")
        many = poses[poses["x"] == poses["x"].max()].set_index("method")
        both = [m for m in few.index if m in many.index and m != "oracle"]
        gain = [few.loc[m, "he_rot_deg"] / many.loc[m, "he_rot_deg"] for m in both]
        gain = [g for g in gain if np.isfinite(g)]
        failing = [m for m in both if few.loc[m, "failure_rate"] > FEW_POSES_FAILING]
        if gain:
            lines.append(
                f"With {fmt_quantity(poses['x'].min(), 'poses')} instead of "
                f"{fmt_quantity(poses['x'].max(), 'poses')} the median hand-eye rotation error "
                f"is up to {fmt_ratio(max(gain))} larger"
                + (f"; with the fewest poses {', '.join(failing)} fail often" if failing else "")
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
    lines = [
        f"Axis diversity: with every calibration rotation about axes within "
        f"{_deg(cone['x'].min())} of one direction, "
        + (
            _join(sorted(narrow.index[parallel]))
            + " are refused as not determined beyond the noise (axes parallel within the "
            "measurement noise)."
            if parallel.any()
            else "no method is refused as parallel within the noise."
        )
    ]
    groups: dict[float, list[str]] = {}
    for m, x in since.items():
        if np.isfinite(x):
            groups.setdefault(float(x), []).append(m)
    for x, ms in sorted(groups.items()):
        lines.append(
            f"No trial of {_join(sorted(ms))} fails from an axis cone of {_deg(x)} on "
            "(every cone: ``tables/handeye.csv``)."
        )
    never = sorted(m for m, x in since.items() if not np.isfinite(x))
    if never:
        lines.append(f"{_join(never)} fail at every axis cone of the sweep.")
    return lines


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
    jitter = sweep[(sweep["x"] == 0.0) & (sweep["method"] != "oracle")].set_index("method")
    if jitter.empty:
        return []
    typical = float(np.nanmin(jitter["he_trans_mm"]))
    # refused in most trials (the consistency check of issue 13): broken down, and said so
    rate = jitter["failure_rate"] if "failure_rate" in jitter else pd.Series(0.0, jitter.index)
    refused = sorted(jitter.index[rate > 0.5])
    broken = sorted(set(jitter.index[jitter["he_trans_mm"] > BREAKDOWN * typical]) | set(refused))
    lead = (
        "With every calibration view aimed at the board centre from the same distance (a point "
        "fixed in both the camera and the board frame)"
    )
    if not broken:
        return [f"{lead} no method breaks down (best median translation error {_mm(typical)})."]
    lines = [
        f"{lead} {_join(broken)} break down: "
        + ("refused in more than half of the trials, or " if refused else "")
        + f"their median translation error is more than {fmt_ratio(BREAKDOWN)} the best "
        f"method's, {_mm(typical)}."
    ]
    for m in refused:
        lines.append(
            f"{m} is refused in {fmt_percent(rate[m])} of those trials: "
            + _cause(jitter.loc[m, "top_reason"], m)
            + "."
        )
    far = sweep[(sweep["x"] == sweep["x"].max()) & (sweep["method"] != "oracle")]
    far = far.set_index("method")
    if sweep["x"].max() > 0.0:
        typical_far = float(np.nanmin(far["he_trans_mm"]))
        restored = [
            m
            for m in broken
            if m in far.index and far.loc[m, "he_trans_mm"] <= RESTORED * typical_far
        ]
        lines.append(
            f"Shifting the views by up to {_mm(sweep['x'].max())} brings "
            + (_join(restored) if restored else "none of them")
            + f" back within {fmt_ratio(RESTORED)} the best."
        )
    return lines


def _which_method_lines(nom: pd.DataFrame, s: pd.DataFrame) -> list[str]:
    """The best method by the nominal seam error, the next one, the ones left out for failing,
    and the rotation spread from which the last method stops failing."""
    ranked = nom[(nom["failure_rate"] < RANKED_FAILING) & np.isfinite(nom["seam_mm"])]
    ranked = ranked[ranked.index != "oracle"].sort_values("seam_mm")
    if ranked.empty:
        return []
    best = ranked.index[0]
    text = (
        "Which method: at the nominal condition the smallest median seam error (corrected "
        f"formula, every noise on) is {best}'s, {_mm(ranked['seam_mm'].iloc[0])}"
    )
    if len(ranked) > 1:
        text += (
            f"; next is {ranked.index[1]} at "
            f"{fmt_ratio(ranked['seam_mm'].iloc[1] / ranked['seam_mm'].iloc[0])} it"
        )
    lines = [text + " (every method: ``tables/handeye.csv`` and the ranking)."]
    out = nom[(nom["failure_rate"] >= RANKED_FAILING) & (nom.index != "oracle")]
    if not out.empty:
        lines.append(
            f"Left out of that comparison, failing in {fmt_percent(RANKED_FAILING)} of the "
            f"nominal trials or more: {_join(out.index)}."
        )
    spread = s[(s["sweep"] == "rot_spread_deg") & (s["method"] != "oracle")]
    if not spread.empty:
        since = {}
        for m, g in spread.groupby("method"):
            g = g.sort_values("x")
            bad = g["x"][g["failure_rate"] > 0]
            later = g["x"] > bad.max() if len(bad) else g["x"] >= g["x"].min()
            since[m] = g["x"][later].min() if later.any() else np.nan
        never = sorted(m for m, x in since.items() if not np.isfinite(x))
        finite = {m: x for m, x in since.items() if np.isfinite(x)}
        if finite:
            last = max(finite, key=finite.get)
            text = (
                f"Over the rotation-spread sweep the last method to stop failing is {last}, from "
                f"{_deg(finite[last])} on"
            )
            text += f"; {_join(never)} failed at every spread." if never else "."
            lines.append(text)
    return lines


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
    out = [
        coverage_sentence(t, sw, x, camera, "measured seam pixels"),
        f"The chessboard corners of the calibration views reach {fmt_number(board['median'])} "
        "of the way to the farthest corner in the median trial.",
    ]
    try:
        c, o = (t.row(sw, x, "oracle", v, metric="seam_mm") for v in ("corrected", "opencv"))
    except KeyError:
        return out
    out.append(
        f"With the true calibration (oracle) at the nominal condition the paper's corrected "
        f"formula on the raw, distorted pixels has a median seam error of "
        f"{fmt_quantity(c['median'], 'mm')}, {_ratio(c['median'], o['median'])} the OpenCV "
        "route's, which undistorts."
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
    glance: tuple[str | os.PathLike, str | os.PathLike] | None = None,
    strict: bool = False,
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
    glance : (path-like, path-like) or None
        ``(verdicts_csv, ranking_csv)``: their sentences open the page (a verdict per claim of
        the paper, what method to use per task; :mod:`eyebench.study.glance`).
    strict : bool
        A finding with more than :data:`eyebench.study.numbers.MAX_NUMBERS` numbers raises
        ``ValueError`` (the tests); otherwise it is kept and a warning names it on stderr, so
        that one long sentence cannot stop a run's report.

    When a study's ``methods`` leaves out a method its findings compare, its section says so
    instead of the findings.
    """
    lines = [
        "Findings",
        "========",
        "",
        "Generated from the tables: each finding is one claim with at most three numbers (the "
        "rest is in the table its section names); an RMSE is followed by its 95 % bootstrap "
        "interval in brackets, ``0.163 [0.147, 0.177] mm``.",
        "",
    ]
    if glance is not None:
        lines += _glance_lines(list(summaries.values()), *glance)
    for study in registry.STUDIES:
        if study.findings is None or (study.monte_carlo and study.name not in summaries):
            continue
        table = Table(read_summary(summaries[study.name])) if study.monte_carlo else None
        extra = {k: read_table(tables[k]) for k in study.findings_tables if k in tables}
        if not study.monte_carlo and len(extra) < len(study.findings_tables):
            continue
        section = config.get(study.name, {})
        try:
            found = [_bullet(f, strict) for f in study.find(FindingsInput(table, section, extra))]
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
        where = study.table_path if study.monte_carlo else _first_table(study)
        if where:
            lines += [f"Every number of this study: ``{where}``.", ""]
    return "\n".join(lines) + "\n"


def _first_table(study) -> str:
    """The first CSV a table study writes ('' if none)."""
    return next((p for p in study.outputs.values() if p.endswith(".csv")), "")


def _bullet(text: str, strict: bool) -> str:
    """A finding's bullet text, checked for its count of numbers (see :func:`findings_rst`)."""
    try:
        return Finding(text).rst()
    except ValueError as err:
        if strict:
            raise
        print(f"eyebench: WARNING {err}", file=sys.stderr)
        return text


def _glance_lines(tables, verdicts_csv, ranking_csv) -> list[str]:
    """The "At a glance" section: the verdict and advice sentences."""
    from eyebench.study import glance

    v = pd.read_csv(verdicts_csv, keep_default_na=False)
    r = pd.read_csv(ranking_csv, keep_default_na=False, na_values=[""])
    r["worst_failure_at"] = r["worst_failure_at"].astype("string").fillna("").astype(str)
    summaries = glance.read_summaries(tables)
    lines = ["At a glance", "-----------", "", "What a reader of the paper should believe:", ""]
    lines += [f"- {f.rst()}" for f in glance.verdict_findings(v)]
    lines += ["", "Which method to use:", ""]
    lines += [f"- {f.rst()}" for f in glance.advice_findings(r, summaries)]
    return lines + [
        "",
        "Every number of these two lists, with the rules and thresholds that decide them: "
        "``results/tables/verdicts.csv`` and ``results/tables/ranking.csv`` (in the report: "
        "0 At a glance).",
        "",
    ]


def write_findings(
    summaries: Mapping[str, str | os.PathLike],
    tables: Mapping[str, str | os.PathLike],
    rst: str | os.PathLike,
    html_path: str | os.PathLike,
    config: Mapping,
    glance: tuple[str | os.PathLike, str | os.PathLike] | None = None,
) -> str:
    """Write the findings as RST and as a self-contained HTML page; returns the RST."""
    from docutils.core import publish_string

    text = findings_rst(summaries, tables, config, glance)
    write_text(text, rst)
    page = publish_string(
        text, writer_name="html5", settings_overrides={"embed_stylesheet": True, "report_level": 4}
    ).decode("utf-8")
    write_text(page, html_path)
    return text
