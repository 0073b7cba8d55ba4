"""Report products of the handeye study, read from its tidy table (never re-running a trial).

- :func:`method_summary`: per (sweep, x, method) the median hand-eye errors, the median seam
  error of the corrected formula and the failure rate;
- :func:`findings_lines`: the study's findings as reStructuredText bullets, with numbers:
  hand-eye accuracy per method at the nominal condition, where TSAI fails silently, what the
  simultaneous methods do with a fixed-point pose set, which error dominates the seam error,
  and which method to use when;
- :func:`write_budget`, :func:`write_method_figures`, :func:`write_findings`: the files of the
  workflow rules in ``workflow/rules/handeye.smk``.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd

from eyebench.handeye.budget import SOURCE_LABELS, budget_figure, budget_table, handeye_sweep_figure
from eyebench.handeye.calibrate import METHODS
from eyebench.study.tidy import (
    provenance,
    read_provenance,
    read_tidy,
    sidecar_path,
    write_csv,
    write_json,
    write_text,
)

__all__ = [
    "findings_lines",
    "method_summary",
    "write_budget",
    "write_findings",
    "write_method_figures",
]

#: Sweeps of the handeye study drawn by :func:`write_method_figures` (those present).
METHOD_SWEEPS = (
    "calib_sigma_px",
    "joint_sigma_deg",
    "n_poses",
    "rot_spread_deg",
    "jitter_mm",
    "meas_sigma_px",
    "known_error_mm",
    "psi_deg",
)


def method_summary(tidy: pd.DataFrame) -> pd.DataFrame:
    """Median errors and failure rate per (sweep, x, method) of the hand-eye methods.

    Parameters
    ----------
    tidy : pandas.DataFrame
        Tidy rows of the handeye study.

    Returns
    -------
    pandas.DataFrame
        Columns ``sweep, x, method, n, failure_rate, he_rot_deg, he_trans_mm, seam_mm``
        (medians over the trials that did not fail; ``seam_mm`` of the corrected formula with
        every noise on),
        ``top_reason`` (the most frequent failure reason, "" if none).
    """
    d = tidy[tidy["method"].isin(METHODS)]
    he = d[d["metric"] == "he_rot_deg"]
    keys = ["sweep", "x", "method"]
    out = he.groupby(keys, sort=False).agg(n=("failed", "size"), failure_rate=("failed", "mean"))

    def median_of(metric: str, variant: str = "") -> pd.Series:
        m = d[(d["metric"] == metric) & (d["variant"] == variant) & ~d["failed"]]
        return m.groupby(keys, sort=False)["value"].median()

    out["he_rot_deg"] = median_of("he_rot_deg")
    out["he_trans_mm"] = median_of("he_trans_mm")
    # the budget sweep has no seam_mm rows: its all-noise corrected configuration is the same
    out["seam_mm"] = median_of("seam_mm", "corrected").combine_first(
        median_of("budget_mm", "all_noise")
    )
    failed = he[he["failed"]]
    top = failed.groupby(keys, sort=False)["reason"].agg(lambda r: r.value_counts().index[0])
    out["top_reason"] = top
    out["top_reason"] = out["top_reason"].fillna("")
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


def _spread_lines(s: pd.DataFrame, tidy: pd.DataFrame) -> list[str]:
    spread = s[s["sweep"] == "rot_spread_deg"]
    if spread.empty:
        return []
    measured = tidy[(tidy["sweep"] == "rot_spread_deg") & (tidy["metric"] == "rot_spread_deg")]
    rms_between = measured.groupby("x")["value"].median()
    lines = []
    tsai = spread[spread["method"] == "TSAI"].set_index("x").sort_index()
    failing = tsai.index[tsai["failure_rate"] > 0.5]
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
    calib = tidy[(tidy["sweep"] == "rot_spread_deg") & (tidy["metric"] == "calib_rms_px")]
    flagged = calib.groupby("x")["failed"].mean()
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
        lines.append(
            f"Where the calibration succeeds, the median hand-eye error at {low['x'].iloc[0]:g} "
            f"deg of rotation spread against {high['x'].iloc[0]:g} deg is "
            + _join(
                f"{m} {_f(low.loc[m, 'he_rot_deg'])} -> {_f(high.loc[m, 'he_rot_deg'])} deg, "
                f"{_f(low.loc[m, 'he_trans_mm'])} -> {_f(high.loc[m, 'he_trans_mm'])} mm"
                for m in low.index
                if m in high.index
            )
            + ": the rotation between the poses sets the accuracy."
        )
    return lines


def _budget_lines(tidy: pd.DataFrame) -> list[str]:
    if "budget" not in set(tidy["sweep"]):
        return []
    table = budget_table(tidy)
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
        lines.append(
            "With the paper's own recipe (printed formula, psi = 0) the RMS seam error is "
            f"{_f(paper['total_rmse_mm'].iloc[0], 3)} mm, "
            f"{100 * paper.loc['printed', 'share']:.2f} % of the budget from the printed formula: "
            "the calibration errors matter only once the formula is corrected."
        )
    return lines


def findings_lines(tidy: pd.DataFrame, nominal: Mapping) -> list[str]:
    """The handeye study's findings, one reStructuredText bullet each, with numbers.

    Parameters
    ----------
    tidy : pandas.DataFrame
        Tidy rows of the handeye study.
    nominal : mapping
        The study's nominal condition (config ``handeye.nominal``).

    Returns
    -------
    list of str
    """
    s = method_summary(tidy)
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
    lines += _spread_lines(s, tidy)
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
                    if few.loc[m, "failure_rate"] > 0.1
                    else ""
                )
                for m in few.index
                if m in many.index
            )
            + "."
        )
    lines += _budget_lines(tidy)
    if not nom.empty:
        lines += _which_method_lines(nom, s)
    return lines


def _jitter_lines(s: pd.DataFrame) -> list[str]:
    """Views aimed at one point (jitter 0) against shifted views: which methods break down.

    A method breaks down when its median translation error is more than ten times the best
    method's; it is restored when, at the largest jitter, it is within three times the best.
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
    broken = sorted(jitter.index[jitter["he_trans_mm"] > 10.0 * typical])
    if not broken:
        return [text + ": no method breaks down."]
    text += f": {', '.join(broken)} break down (more than ten times the best method's error)"
    far = sweep[sweep["x"] == sweep["x"].max()].set_index("method")
    if sweep["x"].max() > 0.0:
        typical_far = float(np.nanmin(far["he_trans_mm"]))
        restored = [
            m for m in broken if m in far.index and far.loc[m, "he_trans_mm"] <= 3.0 * typical_far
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
    ranked = nom[(nom["failure_rate"] < 0.05) & np.isfinite(nom["seam_mm"])]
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
    out = nom[(nom["failure_rate"] >= 0.05) & (nom.index != "oracle")]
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


def write_budget(tidy_path, csv, html_path, png) -> pd.DataFrame:
    """The error budget table (CSV + HTML) and its stacked-bar figure.

    Parameters
    ----------
    tidy_path : path-like
        ``results/tidy/handeye.parquet``.
    csv, html_path, png : path-like
        Destinations; the provenance record (this module's code hash, and under ``source`` the
        tidy table's record) goes to :func:`eyebench.study.tidy.sidecar_path` ``(csv)``.

    Returns
    -------
    pandas.DataFrame
        :func:`eyebench.handeye.budget.budget_table`.
    """
    from eyebench.study.aggregate import to_html

    table = budget_table(read_tidy(tidy_path))
    write_csv(table, csv)
    prov = provenance(None, code=__name__)
    prov["source"] = read_provenance(tidy_path)  # the trials': config hash, code, versions
    write_json(prov, sidecar_path(csv))
    shown = table.copy()
    for c in ("rmse_mm", "total_rmse_mm", "rss_mm"):
        shown[c] = shown[c].map(lambda v: _f(v, 3))
    shown["share"] = shown["share"].map(
        lambda v: "n/a" if not np.isfinite(v) else f"{100 * v:.1f} %"
    )
    shown["source"] = shown["source"].map(SOURCE_LABELS)
    note = (
        "RMS seam error with one source switched on alone; share of the budget's summed mean "
        "squares; total = all sources on together; rss = root of the summed mean squares."
    )
    write_text(to_html(shown, "Hand-eye study: error budget of the seam error", note), html_path)
    Path(png).parent.mkdir(parents=True, exist_ok=True)
    budget_figure(table, png)
    return table


def write_method_figures(tidy_path, out_dir, sweeps=METHOD_SWEEPS) -> list[str]:
    """One hand-eye error and failure-rate figure per sweep, ``<out_dir>/<sweep>.png``.

    Parameters
    ----------
    tidy_path : path-like
    out_dir : path-like
        Created if missing.
    sweeps : sequence of str
        Sweeps to draw; those absent from the table are skipped.

    Returns
    -------
    list of str
        The files written.
    """
    tidy = read_tidy(tidy_path)
    os.makedirs(out_dir, exist_ok=True)
    written = []
    for sweep in sweeps:
        if sweep in set(tidy["sweep"]):
            path = os.path.join(out_dir, f"{sweep}.png")
            handeye_sweep_figure(tidy, sweep, path)
            written.append(path)
    return written


def write_findings(tidy_path, rst, nominal: Mapping) -> str:
    """The findings of the handeye study as a reStructuredText section.

    Parameters
    ----------
    tidy_path : path-like
    rst : path-like
        Destination.
    nominal : mapping
        Config ``handeye.nominal``.

    Returns
    -------
    str
        The text written.
    """
    lines = findings_lines(read_tidy(tidy_path), nominal)
    title = "Eye-in-hand end to end (hand-eye calibration)"
    text = (
        title + "\n" + "-" * len(title) + "\n\n" + "\n".join(f"- {line}" for line in lines) + "\n"
    )
    write_text(text, rst)
    return text
