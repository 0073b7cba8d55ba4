"""The real eye-in-hand study's table, figure and findings (issue 11, sections 1 and 4).

The experiment itself is :func:`eyebench.real.eye_in_hand.leave_one_view_out` (its docstring
has the protocol and the choice of frame); this module turns its tidy rows into

- :func:`summary_table`: one row per (dataset, handeye, variant, metric) with ``n``,
  ``n_failed``, ``failure_rate``, ``rmse``, ``mean``, ``median``, ``p95`` with percentile
  bootstrap intervals over the held-out views (:func:`eyebench.study.stats.summarize`, each
  group seeded by its identity), ``max`` and the most frequent failure reason;
- :func:`per_view_figure`: every method's error per held-out view, one panel per variant, and
  the chain's reprojection error against the calibration's RMS, and psi;
- :func:`findings_lines`: sentences whose every number is read from the summary table (and,
  when given, from the synthetic hand-eye study's summary).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from eyebench.handeye.calibrate import METHODS
from eyebench.real.eye_in_hand import CALIBRATION, MAIN_METRIC, STUDY, VARIANTS
from eyebench.study.seeds import group_seed
from eyebench.study.stats import STATISTICS, summarize

__all__ = ["SUMMARY_COLUMNS", "findings_lines", "per_view_figure", "summary_table"]

KEY = ["dataset", "handeye", "variant", "metric"]
SUMMARY_COLUMNS = [
    *KEY,
    "n",
    "n_failed",
    "failure_rate",
    *[c for s in STATISTICS for c in (s, f"{s}_lo", f"{s}_hi")],
    "max",
    "top_reason",
]
#: Panel titles of the per-view figure, in panel order (best model first).
_VARIANT_TITLE = {
    "opencv": "OpenCV (undistortPoints + ray cut)",
    "paper/corrected_undistorted": "paper, corrected, undistorted pixels",
    "paper/corrected": "paper, corrected, raw pixels",
    "paper/corrected_psi0_undistorted": "paper, corrected, psi = 0, undistorted",
    "paper/corrected_psi0": "paper, corrected, psi = 0, raw pixels",
    "paper/printed": "paper, as printed (board frame)",
    "paper/printed_robot_base": "paper, as printed (robot base frame)",
}


def summary_table(
    tidy: pd.DataFrame, n_boot: int = 1000, level: float = 0.95, base_seed: int = 0
) -> pd.DataFrame:
    """Summary statistics over the held-out views of every (dataset, handeye, variant, metric).

    Parameters
    ----------
    tidy : pandas.DataFrame
        Rows of :func:`eyebench.real.eye_in_hand.leave_one_view_out` (``sweep`` is the data
        set, ``method`` the hand-eye method).
    n_boot : int
        Bootstrap resamples per interval (0: no intervals).
    level : float
        Confidence level of the intervals.
    base_seed : int
        Seeds each group's bootstrap together with the group's identity.

    Returns
    -------
    pandas.DataFrame
        Columns :data:`SUMMARY_COLUMNS`, sorted by the key.
    """
    df = tidy[tidy["study"] == STUDY].rename(columns={"sweep": "dataset", "method": "handeye"})
    if df.empty:
        raise ValueError(f"summary_table: no rows of study {STUDY!r}")
    out = []
    for key, g in df.groupby(KEY, sort=True):
        rng = np.random.default_rng(group_seed(int(base_seed), "bootstrap", STUDY, *key))
        s = summarize(g["value"].to_numpy(), g["failed"].to_numpy(), rng, n_boot, level)
        reasons = g.loc[g["failed"], "reason"]
        s["top_reason"] = reasons.value_counts().index[0] if len(reasons) else ""
        out.append({**dict(zip(KEY, key, strict=True)), **s})
    return pd.DataFrame(out)[SUMMARY_COLUMNS]


def _methods(df: pd.DataFrame) -> list[str]:
    present = set(df["method"])
    return [m for m in METHODS if m in present]


def per_view_figure(tidy: pd.DataFrame, dataset: str, path) -> None:
    """Every method's error per held-out view of one data set (PNG).

    One panel per variant (``loo_err_mm`` against the held-out view, one line per hand-eye
    method; y scales differ: the printed formula is off by decimetres, the others by
    millimetres), then the chain's reprojection error with the calibration RMS, then psi.

    Parameters
    ----------
    tidy : pandas.DataFrame
        Rows of :func:`eyebench.real.eye_in_hand.leave_one_view_out`.
    dataset : str
        The data set's name (``sweep``).
    path : path-like
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    d = tidy[(tidy["study"] == STUDY) & (tidy["sweep"] == dataset)]
    if d.empty:
        raise ValueError(f"per_view_figure: no rows of data set {dataset!r}")
    methods = _methods(d)
    present = set(d["variant"])
    variants = [v for v in _VARIANT_TITLE if v in present]
    variants += [v for v in VARIANTS if v in present and v not in _VARIANT_TITLE]
    panels = len(variants) + 2
    ncols = 3
    nrows = -(-panels // ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(13.0, 3.0 * nrows), sharex=True)
    axes = axes.ravel()
    colors = plt.get_cmap("tab10")
    markers = "osD^v<>"

    def lines(ax, metric, variant):
        for k, m in enumerate(methods):
            sel = d[(d["method"] == m) & (d["variant"] == variant) & (d["metric"] == metric)]
            sel = sel.sort_values("trial")
            ax.plot(
                sel["trial"],
                sel["value"],
                marker=markers[k % len(markers)],
                ms=3,
                lw=0.8,
                color=colors(k),
                label=m,
            )
            bad = sel[sel["failed"]]
            if len(bad):
                ax.plot(bad["trial"], np.zeros(len(bad)), "x", color=colors(k), ms=6)

    for ax, variant in zip(axes, variants, strict=False):
        lines(ax, MAIN_METRIC, variant)
        ax.set_title(_VARIANT_TITLE.get(variant, variant), fontsize=9)
        ax.set_ylabel("held-out view error, mm (RMS)", fontsize=8)
    ax = axes[len(variants)]
    lines(ax, "chain_reproj_px", "")
    calib = d[(d["method"] == CALIBRATION) & (d["metric"] == "calib_rms_px")].sort_values("trial")
    ax.plot(calib["trial"], calib["value"], "k--", lw=1.2, label="calibration RMS")
    ax.set_yscale("log")
    ax.set_title("chain reprojection of the held-out view vs calibration RMS", fontsize=9)
    ax.set_ylabel("px (RMS)", fontsize=8)
    ax = axes[len(variants) + 1]
    lines(ax, "psi_deg", "")
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_title("camera roll psi in the measurement frame", fontsize=9)
    ax.set_ylabel("psi, deg", fontsize=8)
    for ax in axes[panels:]:
        ax.set_visible(False)
    for ax in axes[:panels]:
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    for ax in axes[max(0, panels - ncols) : panels]:
        ax.set_xlabel("held-out view", fontsize=8)
        ax.xaxis.set_tick_params(labelbottom=True)
    handles, labels = axes[len(variants)].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8, frameon=False)
    fig.suptitle(
        f"{dataset}: leave one view out, error of every hand-eye method per held-out view "
        "(x: failed)",
        fontsize=10,
    )
    fig.tight_layout(rect=(0.0, 0.03, 1.0, 1.0))
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _get(s: pd.DataFrame, dataset: str, handeye: str, variant: str, metric: str, stat: str):
    row = s[
        (s["dataset"] == dataset)
        & (s["handeye"] == handeye)
        & (s["variant"] == variant)
        & (s["metric"] == metric)
    ]
    if row.empty:
        return np.nan
    return float(row[stat].iloc[0])


def _f(x: float, digits: int = 2) -> str:
    if not np.isfinite(x):
        return "n/a"
    return f"{x:.{digits}f}" if abs(x) < 100 else f"{x:.0f}"


def _synthetic_line(
    s_real: pd.DataFrame,
    dataset: str,
    methods: Sequence[str],
    handeye_summary: pd.DataFrame,
    sigma: float,
) -> str | None:
    h = handeye_summary
    h = h[
        (h["sweep"] == "calib_sigma_px")
        & (h["metric"] == "seam_mm")
        & (h["variant"] == "opencv")
        & h["method"].isin(methods)
    ]
    if h.empty:
        return None
    xs = np.unique(h["x"].to_numpy())
    x = float(xs[np.argmin(np.abs(xs - sigma))])
    pred = h[h["x"] == x].groupby("method")["median"].first()
    real = pd.Series(
        {m: _get(s_real, dataset, m, "opencv", MAIN_METRIC, "median") for m in pred.index}
    )
    ratio = (real / pred).replace([np.inf, -np.inf], np.nan).dropna()
    if ratio.empty:
        return None
    return (
        f"Against the synthetic hand-eye study at the nearest matched corner noise "
        f"(calib_sigma_px = {x:g} px against {sigma:.3f} px per coordinate here; its other "
        f"conditions at their nominal values, its own camera, board and PUMA 560 poses): it "
        f"predicts a median OpenCV seam error of {_f(pred.min())}-{_f(pred.max())} mm over "
        f"the methods, the real robot gives {_f(real.min())}-{_f(real.max())} mm, "
        f"{_f(ratio.min(), 1)}-{_f(ratio.max(), 1)} times as much: the gap is what the "
        f"synthetic study does not model, the robot's own pose error above all (the chain's "
        f"reprojection error, above)."
    )


def findings_lines(summary: pd.DataFrame, handeye_summary: pd.DataFrame | None = None) -> list[str]:
    """Findings of the real eye-in-hand study, every number read from the tables.

    Parameters
    ----------
    summary : pandas.DataFrame
        :func:`summary_table` of the study.
    handeye_summary : pandas.DataFrame or None
        The synthetic hand-eye study's summary table (columns of
        :data:`eyebench.study.aggregate.SUMMARY_COLUMNS`); None: no comparison.

    Returns
    -------
    list of str
        One paragraph per finding.
    """
    lines = []
    s = summary
    for dataset in sorted(set(s["dataset"])):
        sd = s[s["dataset"] == dataset]
        methods = [m for m in METHODS if m in set(sd["handeye"])]
        if not methods:
            continue

        def med(
            variant, metric=MAIN_METRIC, stat="median", sd=sd, dataset=dataset, methods=methods
        ):
            return pd.Series({m: _get(sd, dataset, m, variant, metric, stat) for m in methods})

        n = int(_get(sd, dataset, CALIBRATION, "", "calib_rms_px", "n"))
        rms = _get(sd, dataset, CALIBRATION, "", "calib_rms_px", "median")
        cv = med("opencv")
        best = cv.idxmin()
        lo, hi = (
            _get(sd, dataset, best, "opencv", MAIN_METRIC, st) for st in ("median_lo", "median_hi")
        )
        failed = {m: int(_get(sd, dataset, m, "opencv", MAIN_METRIC, "n_failed")) for m in methods}
        fail_txt = (
            "; failed folds: " + ", ".join(f"{m} {k}" for m, k in failed.items() if k)
            if any(failed.values())
            else ""
        )
        lines.append(
            f"{dataset}: leaving each of the {n} views out in turn, the intrinsics (RMS "
            f"{_f(rms, 3)} px, median over folds), the mount and the board's pose in base from "
            f"the others locate the held-out view's corners on the board plane with a median "
            f"RMS error of {_f(cv[best])} mm by the OpenCV route with {best}, "
            f"{_f(cv.min())}-{_f(cv.max())} mm over the seven hand-eye methods "
            f"(95 % interval of the best: {_f(lo)}-{_f(hi)} mm){fail_txt}."
        )
        corr, und = med("paper/corrected"), med("paper/corrected_undistorted")
        psi0u = med("paper/corrected_psi0_undistorted")
        psi_med, psi_max = med("", "abs_psi_deg"), med("", "abs_psi_deg", "max")
        psi0_max = med("paper/corrected_psi0_undistorted", stat="max")
        printed = med("paper/printed")
        printed_base = med("paper/printed_robot_base")
        lines.append(
            f"What each of the paper's simplifications adds on real data ({best}, medians): "
            f"the missing lens model {_f(corr[best] - und[best])} mm (corrected formula on "
            f"raw pixels {_f(corr[best])} mm, on undistorted pixels {_f(und[best])} mm, the "
            f"same as OpenCV's {_f(cv[best])} mm); psi = 0 (eq. 2-1) another "
            f"{_f(psi0u[best] - und[best])} mm ({_f(psi0u[best])} mm on undistorted pixels) "
            f"with the camera rolled by a median {_f(psi_med[best])} degrees against the board's "
            f"rows (largest roll {_f(psi_max[best], 1)} degrees, largest error "
            f"{_f(psi0_max[best])} mm); the printed formula (erratum E8) misses by "
            f"{_f(printed[best])} mm in the board frame and {_f(printed_base[best])} mm in the "
            f"robot base frame: its error is a property of the frame whose origin its line "
            f"passes through."
        )
        chain = med("", "chain_reproj_px")
        scatter_mm = med("", "board_scatter_mm")
        scatter_deg = med("", "board_scatter_deg")
        lines.append(
            f"The robot's own pose error: through the chain (robot pose, mount, board pose in "
            f"base) the held-out view's corners reproject with a median RMS of "
            f"{_f(chain.min())}-{_f(chain.max())} px over the methods, "
            f"{_f(chain.min() / rms, 0)}-{_f(chain.max() / rms, 0)} times the calibration's "
            f"{_f(rms, 3)} px (which fits each view's board pose to its own pixels); the "
            f"board's pose in base, one per training view, scatters by "
            f"{_f(scatter_mm.min())}-{_f(scatter_mm.max())} mm and "
            f"{_f(scatter_deg.min(), 3)}-{_f(scatter_deg.max(), 3)} degrees (RMS about the "
            f"mean, median over folds). Synthetic data has neither."
        )
        if handeye_summary is not None:
            line = _synthetic_line(sd, dataset, methods, handeye_summary, rms / np.sqrt(2.0))
            if line:
                lines.append(line)
    return lines
