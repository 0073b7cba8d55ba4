"""Error budget of the end-to-end seam error, and the figures of the hand-eye study.

The budget reads the tidy rows of the ``budget`` sweep (metric ``budget_mm``, one variant per
source, see :data:`eyebench.handeye.study.BUDGET`). For every method and source it takes the
mean squared seam error over the trials in which **every** configuration of that method
succeeded (paired trials, so the shares compare like with like), and the share of a source is
its mean squared error over the sum of those of the sources of its budget:

- ``paper`` budget: all seven sources (calibration pixel noise through the intrinsics, the
  hand-eye error, measurement joint noise, measurement pixel noise, known-height error, the
  psi = 0 simplification and the printed formula); its total is ``all`` (every error on, the
  paper's printed psi = 0 recipe);
- ``noise`` budget: the five noise sources only; its total is ``all_noise`` (every noise on,
  corrected formula), the error a user of the corrected formulas gets;
- ``psi0`` budget: the noise sources and the psi = 0 simplification; its total is
  ``all_psi0`` (every noise on, corrected formula with the psi = 0 matrix of eq. 2-1).

Shares of mean squared errors add up for independent errors that are small enough to act
linearly; the table gives the total measured with all sources on next to the root of the sum
of the separate mean squares (``rss_mm``), so interactions (errors that compensate, like an
intrinsic error absorbed by the hand-eye estimate) are visible, not hidden.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from eyebench.handeye.calibrate import METHODS

__all__ = [
    "BUDGETS",
    "SOURCE_LABELS",
    "budget_figure",
    "budget_table",
    "handeye_sweep_figure",
]

#: Budget name -> (its sources, the configuration measuring its total).
BUDGETS = {
    "paper": (
        ("calib_px", "handeye", "joint", "meas_px", "known_height", "psi_zero", "printed"),
        "all",
    ),
    "noise": (("calib_px", "handeye", "joint", "meas_px", "known_height"), "all_noise"),
    "psi0": (("calib_px", "handeye", "joint", "meas_px", "known_height", "psi_zero"), "all_psi0"),
}
SOURCE_LABELS = {
    "calib_px": "calibration pixel noise (intrinsics)",
    "handeye": "hand-eye error",
    "joint": "joint noise (measurement)",
    "meas_px": "measurement pixel noise",
    "known_height": "known-height error",
    "psi_zero": "psi = 0 simplification",
    "printed": "printed formula",
}
_COLUMNS = [
    "budget",
    "method",
    "source",
    "rmse_mm",
    "share",
    "total_rmse_mm",
    "rss_mm",
    "n",
    "n_failed",
]


def budget_table(tidy: pd.DataFrame, methods=None) -> pd.DataFrame:
    """The error budget of every method from the tidy rows of the ``budget`` sweep.

    Parameters
    ----------
    tidy : pandas.DataFrame
        Tidy rows of the handeye study (other sweeps and metrics are ignored).
    methods : sequence of str or None
        Methods in table order; None: :data:`eyebench.handeye.METHODS` then ``oracle``, those
        present.

    Returns
    -------
    pandas.DataFrame
        One row per (budget, method, source): ``rmse_mm`` (RMS over the paired trials of the
        per-trial seam RMS error with that source alone), ``share`` (of the budget's sum of
        mean squares, 0..1), ``total_rmse_mm`` (all sources on), ``rss_mm`` (root of the sum
        of the separate mean squares), ``n`` (trials of the method), ``n_failed`` (trials
        dropped because a configuration failed). A method with no complete trial has NaN
        values.
    """
    rows = tidy[(tidy["sweep"] == "budget") & (tidy["metric"] == "budget_mm")]
    if rows.empty:
        raise ValueError("budget_table: no rows of the budget sweep (metric budget_mm)")
    present = list(dict.fromkeys(rows["method"]))
    if methods is None:
        methods = [m for m in (*METHODS, "oracle") if m in present]
    wide = rows.pivot_table(
        index=["method", "trial"], columns="variant", values="value", aggfunc="first", dropna=False
    )
    out = []
    for budget, (sources, total) in BUDGETS.items():
        needed = [*sources, total]
        missing = [s for s in needed if s not in wide.columns]
        if missing:
            raise ValueError(f"budget_table: no rows for source(s) {missing}")
        for method in methods:
            w = wide.loc[method, needed] if method in wide.index.get_level_values(0) else None
            n = 0 if w is None else len(w)
            complete = None if w is None else w.dropna()
            n_ok = 0 if complete is None else len(complete)
            if n_ok:
                mse = (complete**2).mean()
                total_rmse = float(np.sqrt(mse[total]))
                rss = float(np.sqrt(mse[list(sources)].sum()))
                denom = float(mse[list(sources)].sum())
            for s in sources:
                out.append(
                    {
                        "budget": budget,
                        "method": method,
                        "source": s,
                        "rmse_mm": float(np.sqrt(mse[s])) if n_ok else np.nan,
                        "share": float(mse[s] / denom) if n_ok and denom > 0 else np.nan,
                        "total_rmse_mm": total_rmse if n_ok else np.nan,
                        "rss_mm": rss if n_ok else np.nan,
                        "n": n,
                        "n_failed": n - n_ok,
                    }
                )
    return pd.DataFrame(out, columns=_COLUMNS)


def budget_figure(table: pd.DataFrame, path) -> None:
    """Stacked bars of the budget shares per method, one panel per budget (PNG).

    Parameters
    ----------
    table : pandas.DataFrame
        Output of :func:`budget_table`.
    path : path-like
        Destination image.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    budgets = list(dict.fromkeys(table["budget"]))
    fig, axes = plt.subplots(1, len(budgets), figsize=(6.0 * len(budgets), 5.6), squeeze=False)
    colours = dict(zip(SOURCE_LABELS, plt.get_cmap("tab10").colors, strict=False))
    for ax, budget in zip(axes[0], budgets, strict=True):
        sub = table[table["budget"] == budget]
        methods = list(dict.fromkeys(sub["method"]))
        shares = sub.pivot(index="method", columns="source", values="share").loc[methods]
        left = np.zeros(len(methods))
        for source in dict.fromkeys(sub["source"]):
            width = 100.0 * shares[source].fillna(0.0).to_numpy()
            ax.barh(methods, width, left=left, color=colours[source], label=SOURCE_LABELS[source])
            left += width
        totals = sub.groupby("method", sort=False)["total_rmse_mm"].first().loc[methods]
        for i, (m, tot) in enumerate(totals.items()):
            ax.text(101.0, i, f"{tot:.3g} mm", va="center", fontsize=8)
            del m
        ax.set_xlim(0.0, 120.0)
        ax.invert_yaxis()
        ax.set_xlabel("share of the summed mean squared seam error, %")
        ax.set_title(f"{budget} budget (right: RMS seam error, all sources on)", fontsize=9)
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


#: axis labels of the hand-eye sweeps
SWEEP_LABEL = {
    "calib_sigma_px": "chessboard corner noise sigma (px)",
    "meas_sigma_px": "seam pixel noise sigma (px)",
    "joint_sigma_deg": "joint-angle noise sigma (deg)",
    "n_poses": "number of calibration poses",
    "rot_spread_deg": "rotation spread of the calibration poses (deg)",
    "jitter_mm": "shift of the calibration poses (mm)",
    "known_error_mm": "error of the known seam height (mm)",
    "psi_deg": "range of the measurement camera's psi (deg)",
}


def handeye_sweep_figure(tidy: pd.DataFrame, sweep: str, path) -> None:
    """Hand-eye errors, seam error (median) and failure rate per method against a sweep (PNG).

    Parameters
    ----------
    tidy : pandas.DataFrame
        Tidy rows of the handeye study.
    sweep : str
        The sweep to plot (e.g. ``"rot_spread_deg"``, where TSAI's silent failure shows).
    path : path-like
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    d = tidy[tidy["sweep"] == sweep]
    he = d[d["metric"].isin(["he_rot_deg", "he_trans_mm"])]
    if he.empty:
        raise ValueError(f"handeye_sweep_figure: no hand-eye rows for sweep {sweep!r}")
    seam = d[(d["metric"] == "seam_mm") & (d["variant"] == "corrected")]
    panels = [
        ("he_rot_deg", he, "hand-eye rotation error, deg"),
        ("he_trans_mm", he, "hand-eye translation error, mm"),
        ("seam_mm", seam, "seam error (corrected), mm"),
    ]
    fig, axes = plt.subplots(4, 1, figsize=(6.4, 10.0), sharex=True)
    methods = list(dict.fromkeys(he["method"])) + ["oracle"]
    for method in methods:
        marker = "s" if method == "oracle" else "o"
        for ax, (metric, rows, _) in zip(axes[:3], panels, strict=True):
            sel = rows[(rows["method"] == method) & (rows["metric"] == metric) & ~rows["failed"]]
            g = sel.groupby("x")["value"].median()
            if len(g):
                ax.plot(g.index, g.to_numpy(), marker=marker, label=method)
        rate = he[(he["method"] == method) & (he["metric"] == "he_rot_deg")]
        if len(rate):
            r = rate.groupby("x")["failed"].mean()
            axes[3].plot(r.index, 100.0 * r.to_numpy(), marker=marker, label=method)
    for ax, (_, _, label) in zip(axes[:3], panels, strict=True):
        ax.set_ylabel(f"{label} (median)", fontsize=8)
        ax.set_yscale("log")
    axes[3].set_ylabel("failed trials, %", fontsize=8)
    axes[3].set_xlabel(SWEEP_LABEL.get(sweep, sweep))
    fig.suptitle(f"Hand-eye methods against {SWEEP_LABEL.get(sweep, sweep)}", fontsize=9)
    x = np.unique(d["x"].to_numpy())
    if x.size > 2 and np.all(x > 0) and x.max() / x.min() > 20:
        axes[3].set_xscale("log")
    axes[3].set_ylim(-5.0, 105.0)
    axes[2].legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
