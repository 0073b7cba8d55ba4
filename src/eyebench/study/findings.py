"""Findings: sentences with their numbers, generated from the summary tables.

Every number in the findings is read from ``results/tables/<study>.csv`` (or the psi map); none is
typed by hand. Each finding is one bullet of reStructuredText; :func:`write_findings` also renders
them to a self-contained HTML page for the report.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from eyebench import scenes
from eyebench.study.aggregate import fmt, read_summary
from eyebench.study.tidy import verify_checksum, write_text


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
    "sigma_px": "px",
    "psi_deg": "deg",
    "n_points": "points",
    "convergence_deg": "deg",
}


def eye_in_hand_findings(t: Table, head: Mapping, psi_map: pd.DataFrame | None) -> list[str]:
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
    if t.has("lens_distance_mm"):
        sweep = "lens_distance_mm"
        xs = t.xs(sweep)
        p0, c0 = (t.rmse(sweep, xs[0], "paper", v) for v in ("printed", "corrected"))
        ratios = [
            t.rmse(sweep, d, "paper", "printed") / t.rmse(sweep, d, "paper", "corrected")
            for d in xs
        ]
        bad = [d for d, r in zip(xs, ratios, strict=True) if r > 2.0]
        first_bad = (
            f"it exceeds twice the corrected error from a lens distance of {fx(bad[0])} mm on"
            if bad
            else "it stays within twice the corrected error over the whole sweep"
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
        out.append(
            f"Dropping the camera roll (psi = 0, eq. 2-1) gives RMS errors of {parts}, against "
            f"{fmt(cpsi)} mm for the full chain at psi = {fx(xs[-1])} deg: the paper's 'without "
            f"loss of generality' holds only for a camera that is not rolled."
        )
    if psi_map is not None and len(psi_map):
        out.append(_psi_map_finding(psi_map))
    if t.has("sigma_px") and 0.0 in t.xs("sigma_px"):
        exact = max(
            t.rmse("sigma_px", 0.0, "paper", "corrected"), t.rmse("sigma_px", 0.0, "opencv")
        )
        out.append(
            f"Without noise the corrected back-projection and the OpenCV route are exact (largest "
            f"RMS error {fmt(exact)} mm), so every error above comes from the perturbation swept."
        )
    for sweep, what in (
        ("known_error_mm", "an error in the known height"),
        ("joint_sigma_deg", "joint-angle noise"),
        ("k1", "unmodelled radial distortion"),
    ):
        if not t.has(sweep):
            continue
        xs = t.xs(sweep)
        xe = xs[np.argmax(np.abs(xs))]
        ref = xs[np.argmin(np.abs(xs))]
        unit = UNITS.get(sweep, "")
        size = f"{fx(xe)} {unit} (sigma)" if sweep != "k1" else f"k1 = {fx(xe)}"
        text = (
            f"With {what} of {size} the corrected back-projection's RMS error is "
            f"{t.ci(sweep, xe, 'paper', 'corrected')} mm, against "
            f"{fmt(t.rmse(sweep, ref, 'paper', 'corrected'))} mm at {fx(ref)}"
        )
        if sweep == "k1":
            text += (
                f"; the OpenCV route, which models the distortion, gives "
                f"{fmt(t.rmse(sweep, xe, 'opencv'))} mm"
            )
        out.append(text + ".")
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
    cx, cy = scenes.HAND_INTRINSICS.K[0, 2], scenes.HAND_INTRINSICS.K[1, 2]
    return (
        f"Over the whole image (noise-free map, seam plane 450 mm along the axis) the psi = 0 "
        f"error reaches {parts}. At psi = {fx(mx.index[-1])} deg it is smallest, "
        f"{fmt(lo['err_mm'])} mm, at the grid pixel ({lo['u']:.0f}, {lo['v']:.0f}) (principal "
        f"point ({cx:.0f}, {cy:.0f})) and largest at ({hi['u']:.0f}, {hi['v']:.0f}), {where}."
    )


def dlt_findings(t: Table, head: Mapping) -> list[str]:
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
    out.append(
        f"Fixed-camera calibration, nominal condition ({sw} = {fx(x)}): held-out reprojection "
        f"RMSE {parts}. The 11-parameter bound is {fmt(b)} px; RMSE / bound: {eff} (OpenCV fits "
        f"10 parameters, zero skew, so it can beat the 11-parameter bound)."
    )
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
        out.append(
            f"Unit of the coordinates: the paper's DLT gives {parts}; its a34 = 1 least squares "
            f"is invariant to the length unit in exact arithmetic, so a difference is Monte-Carlo "
            f"error or rounding."
        )
    return out


def locate_findings(t: Table, head: Mapping) -> list[str]:
    sw, x = head["sweep"], float(head["x"])
    p, g, b = (t.rmse(sw, x, m) for m in ("paper", "gold", "crlb"))
    out = [
        f"Single-image location with z known (section 3.2), nominal ({sw} = {fx(x)}): with the "
        f"paper's DLT the RMS 3D error is {t.ci(sw, x, 'paper')} mm, with a gold-standard P "
        f"{t.ci(sw, x, 'gold')} mm, with the exact P {t.ci(sw, x, 'true')} mm; the bound "
        f"including the calibration error is {fmt(b)} mm (paper {_ratio(p, b)}, gold "
        f"{_ratio(g, b)} times it)."
    ]
    if t.has("known_error_mm"):
        xe = t.xs("known_error_mm")[-1]
        out.append(
            f"An error of {fx(xe)} mm (sigma) in the known coordinate raises it to "
            f"{fmt(t.rmse('known_error_mm', xe, 'paper'))} mm (paper) and "
            f"{fmt(t.rmse('known_error_mm', xe, 'true'))} mm (exact P)."
        )
    return out


def triangulation_findings(t: Table, head: Mapping) -> list[str]:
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
    return out


def zhang_findings(zhang_csv: str | os.PathLike) -> list[str]:
    """Real data (Zhang 1998): the OpenCV baseline against the published calibration, the
    share of the difference the missing skew explains, and the paper's DLT on a planar target."""
    from eyebench import DegenerateGeometryError, paper
    from eyebench.zhang import load_zhang1998, skew_effect

    z = pd.read_csv(zhang_csv).set_index("parameter")
    eff = skew_effect()
    shares = {k: eff[k] / z.loc[k, "diff"] for k in ("fx", "fy", "u0", "v0")}
    verdict = (
        "the missing skew explains nearly all of it"
        if min(shares.values()) > 0.8
        else "the missing skew explains only part of it"
    )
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
    model, views, _ = load_zhang1998()
    try:
        paper.dlt_calibrate(model, views[0])
        out.append("The paper's DLT did not detect the planar target (unexpected).")
    except DegenerateGeometryError as exc:
        out.append(
            "The paper's 11-parameter DLT cannot be run on this target: eyebench raises "
            f'DegenerateGeometryError ("{exc}"). With every point at Z = 0 the third column of P '
            "multiplies zeros, so eq. (3-1) is rank deficient; the paper's method needs a "
            "non-coplanar rig (the fixed-camera studies use a 3D volume)."
        )
    return out


BUILDERS = {
    "eye_in_hand": eye_in_hand_findings,
    "dlt": dlt_findings,
    "locate": locate_findings,
    "triangulation": triangulation_findings,
}
TITLES = {
    "eye_in_hand": "Eye-in-hand (section 2)",
    "dlt": "Fixed camera: calibration (section 3.1)",
    "locate": "Fixed camera: one image, one known coordinate (section 3.2)",
    "triangulation": "Fixed cameras: two-image triangulation (section 3.2, eq. 3-2)",
}


def findings_rst(
    tables: Sequence[str | os.PathLike],
    psi_map: str | os.PathLike | None,
    config: Mapping,
    sections: Sequence[str | os.PathLike] = (),
    zhang: str | os.PathLike | None = None,
) -> str:
    """The findings as reStructuredText, one section per study, one bullet per finding.

    ``sections`` are ready-made RST sections (e.g. the handeye study's) appended at the end;
    summary tables of studies without a builder here are skipped (their section comes that way).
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
    if psi_map is not None:
        verify_checksum(psi_map)
    pm = pd.read_parquet(psi_map) if psi_map is not None else None
    for path in tables:
        t = Table(read_summary(path))
        if t.study not in BUILDERS:
            continue
        builder = BUILDERS[t.study]
        args = (t, config[t.study]["headline"]) + ((pm,) if t.study == "eye_in_hand" else ())
        title = TITLES[t.study]
        lines += [title, "-" * len(title), ""]
        try:
            found = builder(*args)
        except KeyError as err:
            chosen = config[t.study].get("methods")
            if chosen is None:  # every method ran: a missing row is a bug, not a choice
                raise
            found = [
                f"Not generated: {err.args[0]}. This config runs only {', '.join(chosen)} "
                f"(``{t.study}.methods``); these findings compare methods it leaves out."
            ]
        for f in found:
            lines.append(f"- {f}")
        lines.append("")
    if zhang is not None:
        title = "Real data: Zhang (1998)"
        lines += [title, "-" * len(title), ""]
        lines += [f"- {f}" for f in zhang_findings(zhang)] + [""]
    for path in sections:
        with open(path, encoding="utf-8") as fh:
            lines += [fh.read().rstrip("\n"), ""]
    return "\n".join(lines) + "\n"


def write_findings(
    tables: Sequence[str | os.PathLike],
    psi_map: str | os.PathLike | None,
    rst: str | os.PathLike,
    html_path: str | os.PathLike,
    config: Mapping,
    sections: Sequence[str | os.PathLike] = (),
    zhang: str | os.PathLike | None = None,
) -> str:
    """Write the findings as RST and as a self-contained HTML page; returns the RST."""
    from docutils.core import publish_string

    text = findings_rst(tables, psi_map, config, sections, zhang)
    write_text(text, rst)
    page = publish_string(
        text, writer_name="html5", settings_overrides={"embed_stylesheet": True, "report_level": 4}
    ).decode("utf-8")
    write_text(page, html_path)
    return text
