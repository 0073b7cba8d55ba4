"""Error budget of the end-to-end seam error.

The budget reads the tidy rows of the ``budget`` sweep (metric ``budget_mm``, one variant per
source, see :data:`eyebench.study.handeye.BUDGET`). For every method and source it takes the
mean squared seam error over the trials in which **every** configuration of that method
succeeded (paired trials, so the shares compare like with like), and the share of a source is
its mean squared error over the sum of those of the sources of its budget:

- ``paper`` budget: all eight sources (calibration pixel noise through the intrinsics, the
  hand-eye error, measurement joint noise, measurement pixel noise, known-height error, the
  lens distortion the paper's formulas do not model, the psi = 0 simplification and the
  printed formula); its total is ``all`` (every error on, the paper's printed psi = 0
  recipe);
- ``noise`` budget: the five noise sources and the lens distortion; its total is
  ``all_noise`` (every noise on, the real lens, corrected formula), the error a user of the
  corrected formulas on the camera's raw pixels gets;
- ``psi0`` budget: those and the psi = 0 simplification; its total is ``all_psi0`` (every
  noise on, the real lens, corrected formula with the psi = 0 matrix of eq. 2-1).

Every source but ``lens`` is measured on the pinhole image of the seam (the lens's distortion
switched off), so that the distortion, which the paper's formulas leave in every pixel, is a
source of its own (zero for a camera without distortion).

Shares of mean squared errors add up for independent errors that are small enough to act
linearly; the table gives the total measured with all sources on next to the root of the sum
of the separate mean squares (``rss_mm``), so interactions (errors that compensate, like an
intrinsic error absorbed by the hand-eye estimate) are visible, not hidden.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from eyebench.handeye.calibrate import METHODS

if TYPE_CHECKING:  # pandas is imported by the function that needs it, not by the chunk jobs
    import pandas as pd

__all__ = ["BUDGETS", "SOURCE_LABELS", "budget_table"]

#: Budget name -> (its sources, the configuration measuring its total).
BUDGETS = {
    "paper": (
        (
            "calib_px",
            "handeye",
            "joint",
            "meas_px",
            "known_height",
            "lens",
            "psi_zero",
            "printed",
        ),
        "all",
    ),
    "noise": (("calib_px", "handeye", "joint", "meas_px", "known_height", "lens"), "all_noise"),
    "psi0": (
        ("calib_px", "handeye", "joint", "meas_px", "known_height", "lens", "psi_zero"),
        "all_psi0",
    ),
}
SOURCE_LABELS = {
    "calib_px": "calibration pixel noise (intrinsics)",
    "handeye": "hand-eye error",
    "joint": "joint noise (measurement)",
    "meas_px": "measurement pixel noise",
    "known_height": "known-height error",
    "lens": "lens distortion (not in the paper's model)",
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
    import pandas as pd

    rows = tidy[(tidy["sweep"] == "budget") & (tidy["metric"] == "budget_mm")]
    if rows.empty:
        raise ValueError("budget_table: no rows of the budget sweep (metric budget_mm)")
    present = list(dict.fromkeys(rows["method"]))
    if methods is None:
        refined = sorted(m for m in present if str(m).startswith("REPROJ("))
        methods = [m for m in (*METHODS, *refined, "oracle") if m in present]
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
