"""The Zhang (1998) real-data study: one job that calibrates the published data and tables it.

:func:`run_table` (the table-study contract of :mod:`eyebench.study.registry`) runs every
computation the findings report, so that they only read tables:

- ``zhang.csv``: :func:`eyebench.zhang.zhang_table` (published against OpenCV's calibration,
  per parameter) with the column ``skew_effect``, what calibrating noise-free pixels of Zhang's
  published camera (with its skew) with OpenCV's zero-skew model moves each parameter by
  (:func:`eyebench.zhang.skew_effect`; NaN for ``skew`` and ``rms``);
- ``zhang_dlt.csv``: the paper's DLT (:func:`eyebench.paper.dlt_calibrate`) on the planar target
  of the first view, one row: ``method, failed, reason`` (it must fail: a plane leaves the third
  column of P undetermined).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd

from eyebench import DegenerateGeometryError, paper
from eyebench import zhang as data
from eyebench.study.aggregate import fmt, to_html
from eyebench.study.tidy import provenance, write_csv, write_json, write_text

#: Parameters whose shift by the missing skew the findings compare with the difference.
SKEW_PARAMETERS = ("fx", "fy", "u0", "v0", "k1", "k2")


def zhang_tables() -> tuple[pd.DataFrame, pd.DataFrame]:
    """The two tables of the study (see the module docstring)."""
    result = data.calibrate_zhang1998()
    table = data.zhang_table(result)
    effect = data.skew_effect(result)
    table["skew_effect"] = [
        effect[p] if p in SKEW_PARAMETERS else np.nan for p in table["parameter"]
    ]
    model, views, _ = data.load_zhang1998()
    try:
        paper.dlt_calibrate(model, views[0])
        dlt = {"method": "paper", "failed": False, "reason": ""}
    except DegenerateGeometryError as exc:
        dlt = {"method": "paper", "failed": True, "reason": str(exc)}
    return table, pd.DataFrame([dlt])


def run_table(section: Mapping, outputs: Mapping[str, str], config: Mapping | None = None) -> None:
    """Write ``outputs``: ``csv`` (zhang.csv), ``html``, ``dlt`` and their provenance records.

    Parameters
    ----------
    section : mapping
        Unused (the study has no parameters).
    outputs : mapping of str to path
    config : mapping or None
        Unused: the data are fixed, so the provenance hashes no config.
    """
    table, dlt = zhang_tables()
    write_csv(table, outputs["csv"])
    write_csv(dlt, outputs["dlt"])
    prov = provenance(None, code=__name__)
    write_json(prov, outputs["provenance"])
    write_json(prov, outputs["dlt_provenance"])
    shown = table.copy()
    for c in shown.columns:
        if pd.api.types.is_float_dtype(shown[c]):
            shown[c] = shown[c].map(lambda v: fmt(v, 5))
    write_text(to_html(shown, "Zhang (1998) calibration data: real images", ""), outputs["html"])
