"""Labels of the Snakemake report's items: study, swept parameter, metric.

The report shows each category's items as a table of their labels, so that a reader picks a
figure by what it shows, not by its file name. The workflow's ``labels=`` helpers
(``workflow/rules/common.smk``) call these at report time (not while the DAG is built).
"""

from __future__ import annotations

import os
from collections.abc import Mapping

import pandas as pd

#: Label keys of every figure, in this order.
KEYS = ("study", "swept parameter", "metric")


def _study_title(study: str) -> str:
    from eyebench.study import registry

    try:
        return registry.study(study).title
    except ValueError:
        return study


def sweep_name(study: str, sweep: str) -> tuple[str, str]:
    """``(name, unit)`` of a swept parameter, from the figures' axis labels."""
    from eyebench.study.figures import SWEEP_LABEL

    if study == "handeye":
        from eyebench.study.figures import HANDEYE_SWEEP_LABEL as HANDEYE

        label = HANDEYE.get(sweep, sweep)
        if label.endswith(")") and "(" in label:
            name, unit = label[:-1].rsplit(" (", 1)
            return name, unit
        return label, "poses" if sweep == "n_poses" else "1"
    return SWEEP_LABEL.get(sweep, (sweep, "1"))


def swept(study: str, sweep: str) -> str:
    """``pixel noise sigma (px)``: a swept parameter with its unit."""
    name, unit = sweep_name(study, sweep)
    return f"{name} ({unit})" if unit not in ("1", "", "count", "poses") else name


def _metric_names(metrics) -> str:
    from eyebench.study.figures import METRIC_LABEL

    return ", ".join(METRIC_LABEL.get(m, m) for m in metrics)


def sweep_figure_labels(study: str, sweep: str, summary_csv: str | os.PathLike) -> dict:
    """Labels of a study's figure against ``sweep``; the metric label is the study's metrics
    (read from its summary table), the same for all its sweep figures.

    The same metric label for every sweep figure of a study is deliberate: Snakemake's report
    turns a label with exactly two values, each on half of a category's items, into a toggle,
    and its page breaks when some item lacks one of the two values (the report's toggle
    heuristic, ``labels.slice(1)`` in its ``AbstractResults``); a per-figure metric (with or
    without a failure panel) would make such a label.
    """
    if study == "handeye":
        from eyebench.study.figures import HANDEYE_PANELS

        metric = ", ".join(label.replace("\n", " ") for _, _, label in HANDEYE_PANELS)
    else:
        s = pd.read_csv(summary_csv, keep_default_na=False)
        col = "metric" if "metric" in s else "quantity" if "quantity" in s else None
        metric = _metric_names(list(dict.fromkeys(s[col]))) if col else "see the caption"
    return {"study": _study_title(study), "swept parameter": swept(study, sweep), "metric": metric}


def labels(study: str, sweep: str, metric: str) -> dict:
    """Labels of a figure whose swept parameter and metric are fixed (not read from a table)."""
    return {"study": _study_title(study), "swept parameter": sweep, "metric": metric}


#: Labels of the figures that are not sweep figures (keys :data:`KEYS`).
FIXED: Mapping[str, dict] = {
    "printed_vs_corrected": {
        "study": "Eye-in-hand, planar seam",
        "swept parameter": "lens distance from the base origin (mm)",
        "metric": "RMS 3D error (mm), printed / corrected",
    },
    "psi_map": {
        "study": "Eye-in-hand, planar seam",
        "swept parameter": "pixel (u, v) over the image, one panel per camera roll psi",
        "metric": "3D error of the psi = 0 back-projection (mm)",
    },
    "scene3d": {
        "study": "all (the synthetic scenes)",
        "swept parameter": "none",
        "metric": "none: geometry in the robot base frame (mm)",
    },
    "handeye_budget": {
        "study": "Eye-in-hand after hand-eye calibration",
        "swept parameter": "error source (one at a time), per hand-eye method",
        "metric": "share of the mean squared seam error (%)",
    },
}
