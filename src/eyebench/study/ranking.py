"""Which method to use: a ranking of the methods of each task over every condition and data set.

A *condition* is one (data set, study, sweep, x, metric) of the summary tables (and of the
real-data tables, each of which is one data set). Within a condition the methods of the task
(:data:`TASKS`) are ranked by RMSE (1 = best; ties share the mean rank; a method whose every
trial failed ranks last; RMSEs below :data:`EXACT` are equal). Over the conditions of a task,
per method:

- ``median_rank`` with a percentile-bootstrap interval over conditions (``rank_lo``,
  ``rank_hi``; :data:`N_BOOT` resamples, generator seeded by the task's identity);
- ``share_near_best``: the share of conditions where its RMSE is within :data:`NEAR_BEST` (10 %)
  of the best method's;
- ``failure_rate``: its mean failure rate over the conditions, and the condition where it
  fails most (``worst_failure``, ``worst_failure_at``).

:func:`advice` turns one task's ranking into the sentence the report shows: what to use, and
when not to.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from eyebench.study.numbers import (
    MAX_NUMBERS,
    Finding,
    count_numbers,
    fmt_percent,
    fmt_rank,
    fmt_x,
)
from eyebench.study.report_labels import sweep_name
from eyebench.study.seeds import group_seed
from eyebench.study.verdicts import label_column

#: A method within this factor of the best RMSE of a condition counts as "near the best".
NEAR_BEST = 1.1
#: RMSEs below this are exact up to rounding (mm, px, deg): they tie.
EXACT = 1e-9
#: Bootstrap resamples of the median rank.
N_BOOT = 1000
#: Confidence level of the median rank's interval.
LEVEL = 0.95
#: Methods near the best in at least this share of the conditions are all recommended.
RECOMMEND_SHARE = 0.9
#: A method failing in more than this share of a condition's trials is "failing" there.
FAILING = 0.05


@dataclass(frozen=True)
class Task:
    """One task: the methods that compete, where their numbers are.

    ``sources`` are ``(study, metrics, variant)``: rows of that study's summary with one of
    the metrics and, if ``variant`` is not None, that variant; ``real`` the same for the
    real-data tables, ``(table, metrics, column, fixed, mapping)``: a row's label is its
    ``column`` (``"label"``: ``method/variant``, as
    :func:`eyebench.study.verdicts.label_column`), rows are restricted to the ``fixed``
    ``(column, value)`` pairs, and ``mapping`` pairs ``(task method, real label)`` (empty:
    the labels are the task's method names).
    """

    key: str
    title: str
    methods: tuple[str, ...]
    sources: tuple[tuple[str, tuple[str, ...], str | None], ...]
    real: tuple[
        tuple[str, tuple[str, ...], str, tuple[tuple[str, str], ...], tuple[tuple[str, str], ...]],
        ...,
    ] = ()
    names: tuple[tuple[str, str], ...] = ()

    def name(self, method: str) -> str:
        return dict(self.names).get(method, method)


TASKS: tuple[Task, ...] = (
    Task(
        "backprojection",
        "Back-projection with one known coordinate (section 2)",
        ("paper/printed", "paper/corrected", "paper/corrected_psi0", "opencv"),
        (("eye_in_hand", ("err3d_mm", "err3d_spatial_mm"), None),),
        (("real_eye_in_hand", ("loo_err_mm",), "variant", (("handeye", "PARK"),), ()),),
        (
            ("paper/printed", "the printed formulas (2-2)-(2-8)"),
            ("paper/corrected", "the corrected ray"),
            ("paper/corrected_psi0", "the corrected ray with ψ = 0"),
            ("opencv", "the OpenCV route"),
        ),
    ),
    Task(
        "calibration",
        "Fixed-camera calibration (section 3.1)",
        ("paper", "normalized", "gold", "opencv"),
        (("dlt", ("reproj_px",), ""),),
        (
            (
                "real_rig",
                ("reproj_px",),
                "label",
                (),
                (
                    ("paper", "paper_dlt/raw"),
                    ("normalized", "dlt_normalized/raw"),
                    ("gold", "dlt_gold_standard/raw"),
                    ("opencv", "opencv/k1k2"),
                ),
            ),
        ),
        (
            ("paper", "the paper's DLT (a34 = 1)"),
            ("normalized", "the normalised DLT"),
            ("gold", "the gold standard"),
            ("opencv", "OpenCV calibrateCamera"),
        ),
    ),
    Task(
        "location",
        "One image, one known coordinate (section 3.2)",
        ("paper", "normalized", "gold", "opencv"),
        (("locate", ("err3d_mm",), ""), ("dlt", ("err3d_mm",), "")),
        (
            (
                "real_rig",
                ("loc_err_mm",),
                "label",
                (),
                (
                    ("paper", "paper_dlt/raw"),
                    ("normalized", "dlt_normalized/raw"),
                    ("gold", "dlt_gold_standard/raw"),
                    ("opencv", "opencv/k1k2"),
                ),
            ),
        ),
        (
            ("paper", "the paper's DLT"),
            ("normalized", "the normalised DLT"),
            ("gold", "the gold-standard P"),
            ("opencv", "OpenCV's P"),
        ),
    ),
    Task(
        "triangulation",
        "Two-image triangulation (eq. 3-2)",
        ("paper", "opencv", "midpoint", "optimal", "mid2", "wmid2", "lindstrom"),
        (("triangulation", ("err3d_mm",), ""),),
        (
            (
                "real_stereo",
                ("grid_fit",),
                "label",
                (),
                (
                    ("paper", "paper_3_2/stereo_calibrate"),
                    ("opencv", "opencv/stereo_calibrate"),
                    ("midpoint", "midpoint/stereo_calibrate"),
                    ("optimal", "optimal/stereo_calibrate"),
                ),
            ),
        ),
        (
            ("paper", "the least squares (3-2)"),
            ("opencv", "cv2.triangulatePoints"),
            ("midpoint", "the midpoint"),
            ("optimal", "the optimal method"),
            ("mid2", "Lee & Civera's mid2"),
            ("wmid2", "Lee & Civera's wmid2"),
            ("lindstrom", "Lindstrom's method"),
        ),
    ),
    Task(
        "handeye",
        "Hand-eye calibration",
        ("TSAI", "PARK", "HORAUD", "ANDREFF", "DANIILIDIS", "SHAH", "LI"),
        (("handeye", ("he_rot_deg", "he_trans_mm"), ""), ("handeye", ("seam_mm",), "corrected")),
        (("real_eye_in_hand", ("loo_err_mm",), "handeye", (("variant", "opencv"),), ()),),
    ),
)

#: Columns of the ranking table, in order.
COLUMNS = [
    "task",
    "method",
    "n_conditions",
    "median_rank",
    "rank_lo",
    "rank_hi",
    "share_near_best",
    "failure_rate",
    "worst_failure",
    "worst_failure_at",
]


def _label(df: pd.DataFrame) -> pd.Series:
    variant = df["variant"].fillna("").astype(str)
    method = df["method"].astype(str)
    return method.where(variant == "", method + "/" + variant)


#: The metrics as a reader names them in a condition.
METRIC_WORDS = {
    "err3d_mm": "3D error",
    "err3d_spatial_mm": "3D error, spatial seam",
    "reproj_px": "held-out reprojection",
    "he_rot_deg": "hand-eye rotation",
    "he_trans_mm": "hand-eye translation",
    "seam_mm": "seam error",
}


def describe(study: str, sweep: str, x: float, metric: str) -> str:
    """A condition as a reader says it: ``at pixel noise sigma = 0.5 px (3D error)``."""
    name, unit = sweep_name(study, sweep)
    try:
        value = fmt_x(x, unit)
    except ValueError:
        value = f"{x:g}"
    return f"at {name} = {value} ({METRIC_WORDS.get(metric, metric)})"


def conditions(
    task: Task,
    summaries: Sequence[pd.DataFrame],
    real: Mapping[str, pd.DataFrame] | None = None,
) -> pd.DataFrame:
    """Long table of the task's (condition, method, rmse, failure_rate) rows.

    Returns
    -------
    pandas.DataFrame
        Columns ``condition`` (key: ``study sweep=x metric`` or ``table dataset metric``),
        ``where`` (the condition as :func:`describe` writes it), ``method``, ``rmse``,
        ``failure_rate``.
    """
    parts = []
    summary = pd.concat(list(summaries), ignore_index=True) if summaries else pd.DataFrame()
    for study, metrics, variant in task.sources:
        if summary.empty:
            break
        s = summary[(summary["study"] == study) & summary["metric"].isin(metrics)].copy()
        if variant is not None:
            s = s[s["variant"].fillna("") == variant]
            s["label"] = s["method"].astype(str)
        else:
            s["label"] = _label(s)
        s = s[s["label"].isin(task.methods)]
        s["condition"] = [
            f"{st} {sw}={x:g} {me}"
            for st, sw, x, me in zip(s["study"], s["sweep"], s["x"], s["metric"], strict=True)
        ]
        s["where"] = [
            describe(study, sw, x, me)
            for sw, x, me in zip(s["sweep"], s["x"], s["metric"], strict=True)
        ]
        parts.append(s[["condition", "where", "label", "rmse", "failure_rate"]])
    for name, metrics, column, fixed, mapping in task.real:
        t = (real or {}).get(name)
        if t is None or t.empty or "rmse" not in t or "metric" not in t:
            continue
        if column != "label" and column not in t:
            continue
        t = t[t["metric"].isin(metrics)].copy()
        for col, value in fixed:
            if col in t:
                t = t[t[col].astype(str) == value]
        labels = label_column(t) if column == "label" else t[column].astype(str)
        if labels is None:
            continue
        back = {real_label: m for m, real_label in mapping} or {m: m for m in task.methods}
        t["label"] = labels.map(back)
        t = t[t["label"].isin(task.methods)]
        if "failure_rate" not in t:
            t["failure_rate"] = t["n_failed"] / t["n"] if "n_failed" in t else 0.0
        ds = t["dataset"].astype(str) if "dataset" in t else name
        t["condition"] = name + " " + ds + " " + t["metric"]
        t["where"] = "on the real data set " + ds
        parts.append(t[["condition", "where", "label", "rmse", "failure_rate"]])
    if not parts:
        return pd.DataFrame(columns=["condition", "where", "method", "rmse", "failure_rate"])
    out = pd.concat(parts, ignore_index=True).rename(columns={"label": "method"})
    return out.reset_index(drop=True)


def rank_conditions(long: pd.DataFrame) -> pd.DataFrame:
    """Per condition: each method's rank (1 = best RMSE) and whether it is near the best.

    Adds ``rank`` and ``near_best`` to ``long`` (a copy). Exact RMSEs (below :data:`EXACT`)
    tie at 0; a method with no RMSE (every trial failed) ranks after every other. Ranks are by
    RMSE over the trials that did not fail; a method failing in more than :data:`FAILING` of
    the trials is never near the best, and the best is that of the methods that do not.
    """
    out = long.copy()
    rmse = out["rmse"].astype(float)
    value = np.where(~np.isfinite(rmse), np.inf, np.where(rmse < EXACT, 0.0, rmse))
    out["_v"] = value
    out["rank"] = out.groupby("condition")["_v"].rank(method="average")
    reliable = out["failure_rate"].astype(float) <= FAILING
    best = out["_v"].where(reliable).groupby(out["condition"]).transform("min")
    best = best.fillna(out.groupby("condition")["_v"].transform("min"))
    out["near_best"] = reliable & np.isfinite(out["_v"]) & (out["_v"] <= NEAR_BEST * best + EXACT)
    return out.drop(columns="_v")


def _bootstrap_median(ranks: np.ndarray, rng: np.random.Generator) -> tuple[float, float]:
    if ranks.size == 0:
        return float("nan"), float("nan")
    idx = rng.integers(0, ranks.size, size=(N_BOOT, ranks.size))
    med = np.median(ranks[idx], axis=1)
    a = (1.0 - LEVEL) / 2.0
    return float(np.quantile(med, a)), float(np.quantile(med, 1.0 - a))


def ranking_table(
    summaries: Sequence[pd.DataFrame],
    real: Mapping[str, pd.DataFrame] | None = None,
    base_seed: int = 0,
    tasks: Sequence[Task] = TASKS,
) -> pd.DataFrame:
    """The ranking of every task's methods (columns :data:`COLUMNS`), best first per task.

    Parameters
    ----------
    summaries : sequence of pandas.DataFrame
        Summary tables (:data:`eyebench.study.aggregate.SUMMARY_COLUMNS`).
    real : mapping or None
        Real-data tables by name; each is one more data set of its tasks.
    base_seed : int
        Seeds the bootstrap of each task's ranks (with the task's key).
    tasks : sequence of Task

    Returns
    -------
    pandas.DataFrame
    """
    rows = []
    for task in tasks:
        ranked = rank_conditions(conditions(task, summaries, real))
        if ranked.empty:
            continue
        conds = sorted(ranked["condition"].unique())
        # bootstrap conditions jointly (the same resample for every method of the task)
        rng = np.random.default_rng(group_seed(int(base_seed), "ranking", task.key))
        idx = rng.integers(0, len(conds), size=(N_BOOT, len(conds)))
        for method in task.methods:
            m = ranked[ranked["method"] == method].set_index("condition")
            if m.empty:
                continue
            r = m["rank"].reindex(conds).to_numpy(dtype=float)
            present = np.isfinite(r)
            med = np.nanmedian(r)
            sample = np.where(present[idx], r[idx], np.nan)
            with warnings.catch_warnings():  # a resample without this method's conditions
                warnings.simplefilter("ignore", RuntimeWarning)
                boot = np.nanmedian(sample, axis=1)
            a = (1.0 - LEVEL) / 2.0
            lo, hi = np.nanquantile(boot, a), np.nanquantile(boot, 1.0 - a)
            fail = m["failure_rate"].astype(float)
            worst = m.loc[fail.idxmax(), "where"] if (fail > 0).any() else ""
            rows.append(
                {
                    "task": task.key,
                    "method": method,
                    "n_conditions": int(present.sum()),
                    "median_rank": float(med),
                    "rank_lo": float(lo),
                    "rank_hi": float(hi),
                    "share_near_best": float(m["near_best"].mean()),
                    "failure_rate": float(fail.mean()),
                    "worst_failure": float(fail.max()),
                    "worst_failure_at": worst,
                }
            )
    out = pd.DataFrame(rows, columns=COLUMNS)
    order = {t.key: i for i, t in enumerate(tasks)}
    out["_t"] = out["task"].map(order)
    out = out.sort_values(["_t", "median_rank", "share_near_best"], ascending=[True, True, False])
    return out.drop(columns="_t").reset_index(drop=True)


def advice(task: Task, ranking: pd.DataFrame, long: pd.DataFrame | None = None) -> Finding:
    """One sentence for a task: which method to use, and when not to, from its ranking.

    Only methods that never fail in more than :data:`FAILING` of a condition's trials are
    recommended (if there are any); of those, the ones near the best in at least
    :data:`RECOMMEND_SHARE` of the conditions, best median rank first (none reaching it: the
    best median rank alone). A better-ranked method that fails is named with where. "When
    not to": the condition where the first of them fails most (if more than :data:`FAILING` of
    its trials fail anywhere), else where it is furthest from the best (``long``: the ranked
    conditions of :func:`rank_conditions`); then the method to avoid, the one least often near
    the best, if it is near the best in less than half of the conditions.
    """
    r = ranking[ranking["task"] == task.key]
    if r.empty:
        return Finding(f"{task.title}: no method of this task ran.", "tables/ranking.csv")
    r = r.sort_values(["median_rank", "share_near_best"], ascending=[True, False])
    reliable = r[r["worst_failure"] <= FAILING]
    candidates = reliable if not reliable.empty else r
    good = candidates[candidates["share_near_best"] >= RECOMMEND_SHARE]
    if good.empty:
        good = candidates.iloc[:1]
    best = good.iloc[0]
    top = r.iloc[0]
    text = (
        f"{task.title}: use {task.name(best['method'])} (near the best in "
        f"{fmt_percent(best['share_near_best'])} of the conditions, median rank "
        f"{fmt_rank(best['median_rank'], best['rank_lo'], best['rank_hi'])})"
    )
    if len(good) > 1:
        others = [task.name(m) for m in good["method"].iloc[1:]]
        text += f", or equally {_join(others)}"
    if top["method"] not in set(good["method"]) and top["worst_failure"] > FAILING:
        text += f"; {task.name(top['method'])} ranks better but fails {top['worst_failure_at']}"
    elif best["worst_failure"] > FAILING:
        text += f"; not {best['worst_failure_at']}, where it fails"
    elif long is not None and not long.empty:
        m = long[(long["method"] == best["method"]) & ~long["near_best"]]
        if not m.empty:
            best_v = long.groupby("condition")["rmse"].min()
            gap = m["rmse"].to_numpy(float) / best_v.reindex(m["condition"]).to_numpy(float)
            worst = m.iloc[int(np.nanargmax(np.where(np.isfinite(gap), gap, np.inf)))]
            cond = long[long["condition"] == worst["condition"]].sort_values("rank")
            text += f"; not {worst['where']}, where {task.name(cond.iloc[0]['method'])} is better"
    bad = r.sort_values("share_near_best").iloc[0]
    if bad["method"] not in set(good["method"]) and bad["share_near_best"] < 0.5:
        clause = (
            f"; avoid {task.name(bad['method'])} (near the best in "
            f"{fmt_percent(bad['share_near_best'])} of the conditions)"
        )
        if count_numbers(text + clause) > MAX_NUMBERS:
            clause = f"; avoid {task.name(bad['method'])}"
        text += clause
    return Finding(text + ".", "tables/ranking.csv")


def _join(items: Sequence[str]) -> str:
    items = list(items)
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " or " + items[-1]
