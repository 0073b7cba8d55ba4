"""Verdicts: one row per claim or formula of the paper, decided from the summary tables.

Each claim (:data:`CLAIMS`) names the paper's method and the reference it is held against (the
corrected geometry, the normalised DLT, the gold-standard P, the optimal triangulation), the
summary rows that measure both, and a small named rule whose thresholds are module constants.
The deciding number is the ratio ``RMSE(paper) / RMSE(reference)`` of the two summary rows,
with the interval ``[rmse_lo / ref_hi, rmse_hi / ref_lo]`` from their 95 % bootstrap intervals
(conservative: it holds whenever both RMSEs are inside their intervals).

A rule returns one of :data:`VERDICTS`:

- ``holds``: the ratio is at most the rule's HOLDS threshold at the nominal condition (the
  study's ``headline`` row) and at every point of the claim's sweep, and no more than
  :data:`MAX_FAILURE_RATE` of the trials failed there (the interval is shown, not used: from
  the marginal RMSE intervals it is much wider than the paired ratio's, since the methods see
  the same trials);
- ``wrong``: the ratio's lower bound exceeds the WRONG threshold at the nominal condition;
- ``holds with a condition``: neither; the condition (the sweep values where it holds) is
  written in the row, and the deciding number is the worst sweep point's.

Real data (``real_eye_in_hand``, ``real_rig``, ``real_stereo`` tables, when the workflow
provides them) gives a second number per claim, read the same way; without them the column
is :data:`eyebench.study.numbers.MISSING` and the row says the verdict rests on synthetic data.
The zero cases are measured by their own noise-free map (:mod:`eyebench.study.zero_cases`,
table ``zero_cases``) against the corrected ray's nominal RMSE. One claim, f = (μ+1)F, has no
table that measures it: its verdict rests on the derivation the row names (``basis``).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from eyebench.study.numbers import (
    MISSING,
    fmt_number,
    fmt_percent,
    fmt_quantity,
    fmt_ratio,
    fmt_x,
)

#: The three verdicts, from best to worst.
VERDICTS = ("holds", "holds with a condition", "wrong")

#: Back-projection with psi = 0 (eq. 2-1): "without loss of generality" holds if it costs at
#: most 10 % of the full chain's RMSE.
PSI_ZERO_HOLDS_RATIO = 1.1
#: ... and is wrong if it at least doubles it at the nominal roll.
PSI_ZERO_WRONG_RATIO = 2.0
#: The printed back-projection (2-2)-(2-8) against the corrected ray.
PRINTED_HOLDS_RATIO = 1.1
PRINTED_WRONG_RATIO = 2.0
#: The zero cases (known coordinate 0): their noise-free error on the plane z = 0 against the
#: corrected ray's RMSE at the nominal noise; holds if the formula adds at most 10 % of it.
ZERO_CASE_HOLDS_RATIO = 1.1
ZERO_CASE_WRONG_RATIO = 2.0
#: The paper's DLT (a34 = 1) against the normalised DLT (Hartley), held-out reprojection.
DLT_HOLDS_RATIO = 1.1
DLT_WRONG_RATIO = 2.0
#: One-image location (section 3.2) with the paper's P against the gold-standard P.
LOCATE_HOLDS_RATIO = 1.1
LOCATE_WRONG_RATIO = 2.0
#: The two-view least squares (3-2) against the optimal (Hartley-Sturm) triangulation.
TWO_VIEW_HOLDS_RATIO = 1.1
TWO_VIEW_WRONG_RATIO = 2.0
#: A formula "holds" only if at most this share of its trials failed at every swept point.
MAX_FAILURE_RATE = 0.01
#: RMSEs below this are exact up to rounding (mm or px): ratios against them are infinite.
EXACT = 1e-9


@dataclass(frozen=True)
class Ratio:
    """RMSE(paper) / RMSE(reference) at one condition, with its interval and failure rate."""

    value: float
    lo: float
    hi: float
    failure_rate: float = 0.0
    x: float = float("nan")

    def text(self) -> str:
        return fmt_ratio(self.value, self.lo, self.hi)


@dataclass(frozen=True)
class Decision:
    """What a rule decided: the verdict, the deciding ratio and the condition text."""

    verdict: str
    ratio: Ratio
    condition: str = ""


def _ratio(row: pd.Series, ref: pd.Series) -> Ratio:
    """The ratio of two summary rows' RMSEs with the conservative interval of their CIs."""

    def div(a: float, b: float) -> float:
        if not np.isfinite(a) or not np.isfinite(b):
            return float("nan")
        if b < EXACT:
            return 1.0 if a < EXACT else float("inf")
        return max(a, 0.0) / b

    fail = max(float(row["failure_rate"]), float(ref["failure_rate"]))
    value = div(row["rmse"], ref["rmse"])
    lo = div(row["rmse_lo"], ref["rmse_hi"])
    hi = div(row["rmse_hi"], ref["rmse_lo"])
    if value == 1.0 and row["rmse"] < EXACT:  # both exact: so is the interval
        lo = hi = 1.0
    return Ratio(value, lo, hi, fail, float(row["x"]))


def ratio_rule(
    nominal: Ratio, sweep: Sequence[Ratio], holds: float, wrong: float, label: str, unit: str
) -> Decision:
    """The shared decision of every ratio rule (see the module docstring).

    Parameters
    ----------
    nominal : Ratio
        At the study's nominal (headline) condition.
    sweep : sequence of Ratio
        At every point of the claim's sweep (may be empty).
    holds, wrong : float
        The rule's thresholds.
    label, unit : str
        The swept parameter, for the condition text.
    """
    ok = [r for r in sweep if r.value <= holds and r.failure_rate <= MAX_FAILURE_RATE]
    where = describe_where(ok, sweep, label, unit) if ok and len(ok) < len(sweep) else ""
    if nominal.lo > wrong:
        return Decision("wrong", nominal, where)
    nominal_ok = nominal.value <= holds and nominal.failure_rate <= MAX_FAILURE_RATE
    if nominal_ok and len(ok) == len(sweep):
        return Decision("holds", nominal, "")
    bad = [r for r in sweep if r not in ok] or [nominal]
    worst = max(bad, key=lambda r: (r.failure_rate, r.lo if np.isfinite(r.lo) else np.inf))
    return Decision("holds with a condition", worst, where or "nowhere on the swept range")


def describe_where(ok: Sequence[Ratio], sweep: Sequence[Ratio], label: str, unit: str) -> str:
    """Where on the sweep a claim holds: ``only at ψ = 0 deg``, ``for ... from a to b``, or
    ``except at ...`` when the points where it holds are not one run of the sorted sweep."""
    xs = sorted(r.x for r in sweep)
    good = sorted(r.x for r in ok)
    if len(good) == 1:
        return f"only at {label} = {fmt_quantity(good[0], unit)}"
    i = xs.index(good[0])
    if xs[i : i + len(good)] == good:
        return f"for {label} from {fmt_quantity(good[0], unit)} to {fmt_quantity(good[-1], unit)}"
    bad = [x for x in xs if x not in good]
    return f"except at {label} = " + ", ".join(fmt_quantity(x, unit) for x in bad)


def verdict_psi_zero(nominal: Ratio, sweep: Sequence[Ratio]) -> Decision:
    """Eq. (2-1), psi = 0 'without loss of generality': thresholds PSI_ZERO_*."""
    return ratio_rule(nominal, sweep, PSI_ZERO_HOLDS_RATIO, PSI_ZERO_WRONG_RATIO, "ψ", "deg")


def verdict_printed(nominal: Ratio, sweep: Sequence[Ratio]) -> Decision:
    """(2-2)-(2-8) as printed against the ray from the lens: thresholds PRINTED_*."""
    return ratio_rule(
        nominal, sweep, PRINTED_HOLDS_RATIO, PRINTED_WRONG_RATIO, "lens distance", "mm"
    )


def verdict_zero_cases(nominal: Ratio, sweep: Sequence[Ratio]) -> Decision:
    """The zero cases of (2-3)-(2-8) against the ray's cut: thresholds ZERO_CASE_*."""
    return ratio_rule(nominal, sweep, ZERO_CASE_HOLDS_RATIO, ZERO_CASE_WRONG_RATIO, "", "mm")


def verdict_dlt(nominal: Ratio, sweep: Sequence[Ratio]) -> Decision:
    """DLT (3-1) with a34 = 1 against the normalised DLT: thresholds DLT_*."""
    return ratio_rule(nominal, sweep, DLT_HOLDS_RATIO, DLT_WRONG_RATIO, "origin depth", "mm")


def verdict_locate(nominal: Ratio, sweep: Sequence[Ratio]) -> Decision:
    """Section 3.2, one image and one known coordinate: thresholds LOCATE_*."""
    return ratio_rule(
        nominal, sweep, LOCATE_HOLDS_RATIO, LOCATE_WRONG_RATIO, "known-coordinate error", "mm"
    )


def verdict_two_view(nominal: Ratio, sweep: Sequence[Ratio]) -> Decision:
    """Eq. (3-2) solved by least squares against optimal triangulation: TWO_VIEW_*."""
    return ratio_rule(
        nominal, sweep, TWO_VIEW_HOLDS_RATIO, TWO_VIEW_WRONG_RATIO, "convergence", "deg"
    )


#: rule -> the names of the module constants it decides by (a rule without one is a bug).
THRESHOLDS: dict[Callable, tuple[str, ...]] = {
    verdict_psi_zero: ("PSI_ZERO_HOLDS_RATIO", "PSI_ZERO_WRONG_RATIO", "MAX_FAILURE_RATE"),
    verdict_printed: ("PRINTED_HOLDS_RATIO", "PRINTED_WRONG_RATIO", "MAX_FAILURE_RATE"),
    verdict_zero_cases: ("ZERO_CASE_HOLDS_RATIO", "ZERO_CASE_WRONG_RATIO", "MAX_FAILURE_RATE"),
    verdict_dlt: ("DLT_HOLDS_RATIO", "DLT_WRONG_RATIO", "MAX_FAILURE_RATE"),
    verdict_locate: ("LOCATE_HOLDS_RATIO", "LOCATE_WRONG_RATIO", "MAX_FAILURE_RATE"),
    verdict_two_view: ("TWO_VIEW_HOLDS_RATIO", "TWO_VIEW_WRONG_RATIO", "MAX_FAILURE_RATE"),
}


def threshold_text(rule: Callable) -> str:
    """``holds if ≤ 1.1 times (PSI_ZERO_HOLDS_RATIO); wrong if > 2 times (...)``."""
    names = THRESHOLDS.get(rule)
    if not names:
        raise KeyError(f"{rule.__name__}: no thresholds registered in THRESHOLDS")
    values = {n: globals()[n] for n in names}
    holds, wrong, fail = names
    return (
        f"holds if the ratio ≤ {fmt_ratio(values[holds])} ({holds}) everywhere "
        f"and ≤ {fmt_percent(values[fail])} of trials fail ({fail}); wrong if its lower bound "
        f"> {fmt_ratio(values[wrong])} ({wrong}) at the nominal condition"
    )


@dataclass(frozen=True)
class Claim:
    """One claim of the paper and how the tables decide it.

    ``method`` and ``reference`` are ``(method, variant)`` rows of ``study``'s summary;
    ``sweep`` is the sweep that shows where the claim holds; ``real`` picks the ratio from the
    real-data tables (or ``None``); ``ratios(claim, summary, headlines, tables)``, if set,
    replaces :func:`claim_ratios` (a claim measured by a table of its own); ``basis`` is set for
    a claim no table measures.
    """

    key: str
    title: str
    where: str
    says: str
    study: str = ""
    method: tuple[str, str] = ("", "")
    reference: tuple[str, str] = ("", "")
    metric: str = "err3d_mm"
    sweep: str = ""
    rule: Callable | None = None
    number: str = ""
    figure: str = ""
    errata: tuple[str, ...] = ()
    real: Callable[[Mapping[str, pd.DataFrame]], Ratio | None] | None = None
    ratios: Callable | None = None
    basis: str = ""
    basis_verdict: str = ""
    basis_threshold: str = ""
    basis_condition: str = ""
    note: str = ""


# ---- real-data look-ups (the real tables are optional; columns as issue 11 specifies) -------


def label_column(table: pd.DataFrame) -> pd.Series:
    """``method/variant`` (or whichever of the two the table has) of every row."""
    method = table["method"].astype(str) if "method" in table else None
    variant = table["variant"].fillna("").astype(str) if "variant" in table else None
    if method is not None and variant is not None:
        return method.where(variant == "", method + "/" + variant).where(
            ~variant.str.contains("/"), variant
        )
    return method if method is not None else variant


def real_ratio(
    tables: Mapping[str, pd.DataFrame],
    name: str,
    metric: str,
    label: str,
    reference: str,
    where: Mapping[str, str] | None = None,
) -> Ratio | None:
    """The RMSE ratio of two labels in a real-data table, or None if it cannot be read.

    Rows are pooled over data sets by taking the first data set (sorted) that has both labels.
    """
    t = tables.get(name)
    if t is None or t.empty or "metric" not in t or "rmse" not in t:
        return None
    t = t[t["metric"] == metric].copy()
    for col, value in (where or {}).items():
        if col in t:
            t = t[t[col].astype(str) == value]
    labels = label_column(t)
    if labels is None:
        return None
    t["_label"] = labels
    for col in ("rmse_lo", "rmse_hi"):
        if col not in t:
            t[col] = t["rmse"]
    if "failure_rate" not in t:
        n, nf = t.get("n"), t.get("n_failed")
        t["failure_rate"] = (nf / n) if n is not None and nf is not None else 0.0
    t["x"] = np.nan
    groups = t.groupby("dataset") if "dataset" in t else [("", t)]
    for _, g in sorted(groups, key=lambda kv: str(kv[0])):
        a, b = g[g["_label"] == label], g[g["_label"] == reference]
        if len(a) >= 1 and len(b) >= 1:
            return _ratio(a.iloc[0], b.iloc[0])
    return None


def _real_eye_in_hand(label: str, reference: str = "paper/corrected") -> Callable:
    def read(tables):
        return real_ratio(
            tables, "real_eye_in_hand", "loo_err_mm", label, reference, {"handeye": "PARK"}
        )

    return read


def _real(name: str, metric: str, label: str, reference: str) -> Callable:
    def read(tables):
        return real_ratio(tables, name, metric, label, reference)

    return read


def _zero_case_ratios(claim: Claim, summary: pd.DataFrame, headlines: Mapping, tables: Mapping):
    """The zero-case map's RMS error (``tables["zero_cases"]``) over the corrected RMSE at the
    eye-in-hand nominal condition, interval from the latter's bootstrap interval."""
    z = tables.get("zero_cases")
    if z is None or z.empty or summary.empty:
        return None, []
    h = headlines[claim.study]
    s = summary[summary["study"] == claim.study]
    ref = _row(s, h["sweep"], float(h["x"]), claim.reference, claim.metric)
    if ref is None:
        return None, []
    e = float(z["rmse"].iloc[0])
    row = pd.Series({"rmse": e, "rmse_lo": e, "rmse_hi": e, "failure_rate": 0.0, "x": np.nan})
    return _ratio(row, ref), []


CLAIMS: tuple[Claim, ...] = (
    Claim(
        key="psi_zero",
        title="ψ = 0 'without loss of generality'",
        where="eq. (2-1)",
        says="Setting the camera roll ψ = 0 simplifies the chain 'without loss of generality'.",
        study="eye_in_hand",
        method=("paper", "corrected_psi0"),
        reference=("paper", "corrected"),
        sweep="psi_deg",
        rule=verdict_psi_zero,
        number="RMSE of the ψ = 0 back-projection / RMSE of the full chain",
        figure="figures/eye_in_hand/psi_deg.png",
        errata=(),
        real=_real_eye_in_hand("paper/corrected_psi0_undistorted", "paper/corrected_undistorted"),
    ),
    Claim(
        key="printed_backprojection",
        title="The back-projection as printed",
        where="eqs. (2-2)-(2-8)",
        says="The points imaging at (u, v) are λ (x0, y0, z0); cut with the known coordinate's "
        "plane they give the other two coordinates.",
        study="eye_in_hand",
        method=("paper", "printed"),
        reference=("paper", "corrected"),
        sweep="lens_distance_mm",
        rule=verdict_printed,
        number="RMSE of the printed formulas / RMSE of the ray from the lens",
        figure="figures/printed_vs_corrected.png",
        errata=("E3", "E4", "E8"),
        real=_real_eye_in_hand("paper/printed_robot_base"),
    ),
    Claim(
        key="zero_cases",
        title="The zero cases",
        where="(2-3)-(2-8), a known coordinate of zero",
        says="For a known coordinate equal to 0 the other two are those of the image point "
        "(x = x0, y = y0 for z = 0).",
        study="eye_in_hand",
        reference=("paper", "corrected"),
        rule=verdict_zero_cases,
        ratios=_zero_case_ratios,
        number="RMS error of the zero case on the table plane through the base origin (no "
        "noise) / RMSE of the corrected ray at the nominal noise",
        figure="tables/zero_cases.html",
        errata=("E8",),
        note="only for image points that lie on the plane",
        real=_real_eye_in_hand("paper/printed"),
    ),
    Claim(
        key="image_distance",
        title="f = (μ+1)F",
        where="§2.1",
        says="The image plane lies at f = (μ+1)F from the lens (μ magnification, F focal length).",
        number="thin-lens identity",
        basis="derivation: the thin-lens equation 1/F = 1/d + 1/f with μ = f/d gives "
        "f = (μ+1)F; no table measures F or μ (the study's cameras are given by f, real data "
        "sets do not record F)",
        basis_verdict="holds with a condition",
        basis_threshold="none: an identity, not a measurement",
        basis_condition="for a thin lens focused on the object, with μ = image distance / "
        "object distance",
    ),
    Claim(
        key="dlt_a34",
        title="The DLT with a34 = 1",
        where="eq. (3-1)",
        says="Six or more known points determine the projection coefficients (a34 = 1).",
        study="dlt",
        method=("paper", ""),
        reference=("normalized", ""),
        metric="reproj_px",
        sweep="origin_depth_mm",
        rule=verdict_dlt,
        number="held-out reprojection RMSE, paper's DLT / normalised DLT",
        figure="figures/dlt/origin_depth_mm.png",
        errata=("E5",),
        real=_real("real_rig", "reproj_px", "paper_dlt/raw", "dlt_normalized/raw"),
    ),
    Claim(
        key="one_image_location",
        title="One-image location with one known coordinate",
        where="§3.2",
        says="With one of the three coordinates known, one image gives the other two directly.",
        study="locate",
        method=("paper", ""),
        reference=("gold", ""),
        sweep="known_error_mm",
        rule=verdict_locate,
        number="RMSE of the location with the paper's P / with the gold-standard P",
        figure="figures/locate/sigma_px.png",
        real=_real("real_rig", "loc_err_mm", "paper_dlt/raw", "dlt_gold_standard/raw"),
    ),
    Claim(
        key="two_view_least_squares",
        title="The two-view least squares",
        where="eq. (3-2)",
        says="Two images give four equations in (x, y, z); 'P is in general invertible, V = P⁻¹F'.",
        study="triangulation",
        method=("paper", ""),
        reference=("optimal", ""),
        sweep="convergence_deg",
        rule=verdict_two_view,
        number="RMSE of (3-2) by least squares / optimal triangulation",
        figure="figures/triangulation/convergence_deg.png",
        errata=("E6", "E7"),
        real=_real(
            "real_stereo", "grid_fit", "paper_3_2/stereo_calibrate", "optimal/stereo_calibrate"
        ),
    ),
)

#: Columns of the verdict table, in order.
COLUMNS = [
    "claim",
    "title",
    "where",
    "paper_says",
    "verdict",
    "threshold",
    "condition",
    "number",
    "synthetic",
    "synthetic_value",
    "synthetic_lo",
    "synthetic_hi",
    "real",
    "real_value",
    "basis",
    "figure",
    "errata",
]


def _sweep_point(study: str, sweep: str, x: float) -> str:
    """``signed depth of the world origin = 0 mm``: a sweep point as a reader says it."""
    from eyebench.study.report_labels import sweep_name

    name, unit = sweep_name(study, sweep)
    try:
        return f"{name} = {fmt_x(x, unit)}"
    except ValueError:
        return f"{name} = {fmt_number(x)}"


def _row(summary: pd.DataFrame, sweep: str, x: float, key: tuple[str, str], metric: str):
    sel = summary[
        (summary["sweep"] == sweep)
        & np.isclose(summary["x"].astype(float), float(x), rtol=1e-12, atol=0)
        & (summary["method"] == key[0])
        & (summary["variant"].fillna("") == key[1])
        & (summary["metric"] == metric)
    ]
    return sel.iloc[0] if len(sel) == 1 else None


def claim_ratios(
    claim: Claim, summary: pd.DataFrame, headline: Mapping
) -> tuple[Ratio | None, list[Ratio]]:
    """The claim's ratio at the nominal (headline) condition and at every point of its sweep."""
    s = summary[summary["study"] == claim.study]

    def at(sweep: str, x: float) -> Ratio | None:
        a = _row(s, sweep, x, claim.method, claim.metric)
        b = _row(s, sweep, x, claim.reference, claim.metric)
        return None if a is None or b is None else _ratio(a, b)

    nominal = at(headline["sweep"], float(headline["x"]))
    xs = np.sort(s.loc[s["sweep"] == claim.sweep, "x"].astype(float).unique())
    sweep = [r for r in (at(claim.sweep, x) for x in xs) if r is not None]
    return nominal, sweep


def verdict_table(
    summaries: Sequence[pd.DataFrame],
    headlines: Mapping[str, Mapping],
    real: Mapping[str, pd.DataFrame] | None = None,
) -> pd.DataFrame:
    """The verdict table: one row per claim of :data:`CLAIMS` (columns :data:`COLUMNS`).

    Parameters
    ----------
    summaries : sequence of pandas.DataFrame
        Summary tables (:data:`eyebench.study.aggregate.SUMMARY_COLUMNS`) of any studies.
    headlines : mapping
        ``study -> {"sweep": ..., "x": ...}``, the nominal condition of each study (config
        ``<study>.headline``).
    real : mapping or None
        Other tables by name: the real-data tables (``real_eye_in_hand``, ``real_rig``,
        ``real_stereo``; missing ones give :data:`~eyebench.study.numbers.MISSING`) and
        ``zero_cases`` (:func:`eyebench.study.zero_cases.write_zero_cases`).

    Returns
    -------
    pandas.DataFrame
    """
    summary = pd.concat(list(summaries), ignore_index=True) if summaries else pd.DataFrame()
    real = dict(real or {})
    rows = []
    for c in CLAIMS:
        row = {
            "claim": c.key,
            "title": c.title,
            "where": c.where,
            "paper_says": c.says,
            "number": c.number,
            "figure": c.figure,
            "errata": ", ".join(c.errata),
            "synthetic_value": np.nan,
            "synthetic_lo": np.nan,
            "synthetic_hi": np.nan,
            "real_value": np.nan,
            "synthetic": MISSING,
            "real": MISSING,
        }
        if c.rule is None:
            row.update(
                verdict=c.basis_verdict,
                threshold=c.basis_threshold,
                condition=c.basis_condition,
                basis=c.basis,
            )
            rows.append(row)
            continue
        have = not summary.empty and c.study in set(summary["study"])
        if c.ratios is not None:
            nominal, sweep = c.ratios(c, summary, headlines, real)
        else:
            nominal, sweep = claim_ratios(c, summary, headlines[c.study]) if have else (None, [])
        real_r = c.real(real) if c.real is not None else None
        if nominal is None:
            row.update(
                verdict="not measured",
                threshold=threshold_text(c.rule),
                condition="",
                basis=f"no {c.study} rows of {c.method[0] or 'its table'} and "
                f"{c.reference[0]} at the nominal condition in this run",
            )
            if real_r is not None:
                row.update(real=real_r.text(), real_value=real_r.value)
            rows.append(row)
            continue
        d = c.rule(nominal, sweep)
        where = "" if d.ratio is nominal else f" at {_sweep_point(c.study, c.sweep, d.ratio.x)}"
        if c.ratios is None:
            where = where or " at the nominal condition"
        row.update(
            verdict=d.verdict,
            threshold=threshold_text(c.rule),
            condition="; ".join(t for t in (d.condition, c.note) if t),
            number=c.number + where,
            synthetic=d.ratio.text()
            + (f", {fmt_percent(d.ratio.failure_rate)} failed" if d.ratio.failure_rate else ""),
            synthetic_value=d.ratio.value,
            synthetic_lo=d.ratio.lo,
            synthetic_hi=d.ratio.hi,
            basis="synthetic study "
            + c.study
            + (
                "; real data: the same ratio on the real-data table"
                if real_r is not None
                else "; no real-data table in this run: the verdict rests on synthetic data"
            ),
        )
        if real_r is not None:
            row.update(real=real_r.text(), real_value=real_r.value)
        rows.append(row)
    return pd.DataFrame(rows)[COLUMNS]
