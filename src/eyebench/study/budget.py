"""The hand-eye study's error budget: its table, page and figure, read from the tidy table.

The budget itself (shares of the seam error per error source over paired trials) is domain
arithmetic, :func:`eyebench.handeye.budget_table`; this module writes the files of the workflow's
``handeye_budget`` rule.
"""

from __future__ import annotations

import os

import numpy as np
import pandas as pd

from eyebench.handeye.budget import SOURCE_LABELS, budget_table
from eyebench.study.aggregate import fmt, to_html
from eyebench.study.figures import budget_figure
from eyebench.study.tidy import (
    provenance,
    read_provenance,
    read_tidy,
    sidecar_path,
    verify_checksum,
    write_csv,
    write_json,
    write_text,
)


def budget_tables(
    tidy: str | os.PathLike,
    csv: str | os.PathLike,
    html_path: str | os.PathLike,
    png: str | os.PathLike,
) -> pd.DataFrame:
    """The hand-eye error budget (:func:`eyebench.handeye.budget_table`): CSV, HTML and figure.

    Parameters
    ----------
    tidy : path-like
        ``results/tidy/handeye.parquet`` (verified on read).
    csv, html_path, png : path-like
        Destinations; the provenance record (this module's code hash, and under ``source`` the
        tidy table's record) goes to :func:`eyebench.study.tidy.sidecar_path` ``(csv)``.

    Returns
    -------
    pandas.DataFrame
    """
    verify_checksum(tidy)
    table = budget_table(read_tidy(tidy))
    write_csv(table, csv)
    prov = provenance(None, code=__name__)
    prov["source"] = read_provenance(tidy)  # the trials': config hash, code, versions
    write_json(prov, sidecar_path(csv))
    shown = table.copy()
    for c in ("rmse_mm", "total_rmse_mm", "rss_mm"):
        shown[c] = shown[c].map(lambda v: fmt(v, 3))
    shown["share"] = shown["share"].map(
        lambda v: "n/a" if not np.isfinite(v) else f"{100 * v:.1f} %"
    )
    shown["source"] = shown["source"].map(SOURCE_LABELS)
    note = (
        "RMS seam error with one source switched on alone; share of the budget's summed mean "
        "squares; total = all sources on together; rss = root of the summed mean squares."
    )
    write_text(to_html(shown, "Hand-eye study: error budget of the seam error", note), html_path)
    budget_figure(table, png)
    return table
