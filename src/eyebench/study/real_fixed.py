"""The real fixed-camera studies, ``real_rig`` and ``real_stereo``: one table job each.

:func:`run_rig_table` and :func:`run_stereo_table` (the jobs of the registered table studies,
:mod:`eyebench.study.real_rig` and :mod:`eyebench.study.real_stereo`) read the data set
directories of the config (``real_data: {rig: [...], stereo: [...]}``, relative to the project
root or absolute; default the package's own copies,
:func:`eyebench.study.real_fixed_inputs.data_dirs`), load and validate every one before computing
anything
(:func:`eyebench.real.rig.load_rig`, :func:`eyebench.real.stereo.load_stereo`), run the
leave-out protocols of :mod:`eyebench.real.rig` and :mod:`eyebench.real.stereo`, and write

- the tidy table (parquet with checksum, CSV copy, provenance sidecar), one row per held-out
  value;
- the summary table (CSV and parquet, each with a checksum, an HTML page, a provenance JSON):
  one row per (dataset, method, variant, metric) with bootstrap intervals over folds or pairs;
- one figure of every method's error per fold (rig) or per held-out pair (stereo).

The findings (:func:`real_rig_findings`, :func:`real_stereo_findings`) read the summary tables
only: what the missing lens model adds to the paper's error, and the paper's DLT + (3-2)
against OpenCV's stereo pipeline.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.ticker import FuncFormatter  # noqa: E402

from eyebench.real import rig, stereo  # noqa: E402
from eyebench.study.aggregate import fmt, to_html  # noqa: E402
from eyebench.study.numbers import fmt_percent, fmt_quantity, fmt_ratio  # noqa: E402
from eyebench.study.real_fixed_inputs import (  # noqa: E402
    data_dirs,
    input_files,
    rig_input_files,
    stereo_input_files,
)
from eyebench.study.tidy import (  # noqa: E402
    atomic_write,
    file_sha256,
    provenance,
    sidecar_path,
    write_checksum,
    write_csv,
    write_json,
    write_parquet,
    write_text,
)

__all__ = [
    "SEED",
    "data_dirs",
    "real_rig_findings",
    "real_stereo_findings",
    "rig_figure",
    "rig_input_files",
    "run_rig_table",
    "run_stereo_table",
    "stereo_figure",
    "stereo_input_files",
]

#: Seed of the rig's fold partition and of both summaries' bootstrap.
SEED = 0


def _bootstrap(config: Mapping) -> tuple[int, float]:
    boot = config.get("bootstrap") or {}
    return int(boot.get("n_resamples", 1000)), float(boot.get("level", 0.95))


def _unique_names(data: Sequence, kind: str) -> None:
    seen: dict[str, Path] = {}
    for d in data:
        if d.name in seen:
            raise ValueError(
                f"real_data.{kind}: {d.directory} and {seen[d.name]} have the same name "
                f"{d.name!r} (dataset.yaml), which the tables could not tell apart"
            )
        seen[d.name] = d.directory


def _write(tidy, summary, outputs, config, kind, title, note) -> None:
    """Every output but the figure: tidy and summary tables, checksums, provenance.

    The provenance hashes what determines the results: every file of the data sets (so that a
    changed data file shows) and the bootstrap settings.
    """
    scope = {
        "real_data": {kind: {f: file_sha256(f) for f in input_files(config, kind)}},
        "bootstrap": config.get("bootstrap"),
    }
    prov = provenance(scope, code=[f"eyebench.study.real_{kind}", "eyebench.study.real_fixed"])
    write_parquet(tidy, outputs["tidy"], prov)
    write_checksum(outputs["tidy"])
    write_csv(tidy, outputs["tidy_csv"])
    write_json(prov, sidecar_path(outputs["tidy"]))
    write_csv(summary, outputs["csv"])
    write_checksum(outputs["csv"])
    write_parquet(summary, outputs["parquet"], prov)
    write_checksum(outputs["parquet"])
    write_json(prov, outputs["provenance"])
    write_text(to_html(readable(summary), title, note), outputs["html"])


def readable(summary: pd.DataFrame) -> pd.DataFrame:
    """Display version of a real-data summary: intervals in brackets, 3 significant digits."""
    rows = []
    for _, r in summary.iterrows():
        row = {k: r[k] for k in ("dataset", "method", "variant", "metric", "unit")}
        row["n"] = int(r["n"])
        row["failed"] = int(r["n_failed"])
        for s in ("median", "rmse", "p95"):
            row[s] = f"{fmt(r[s])} [{fmt(r[f'{s}_lo'])}, {fmt(r[f'{s}_hi'])}]"
        row["max"] = fmt(r["max"])
        rows.append(row)
    return pd.DataFrame(rows)


# --- the two jobs ------------------------------------------------------------------------------


def run_rig_table(section: Mapping, outputs: Mapping[str, str], config: Mapping) -> None:
    """The ``real_rig`` job: every rig directory, k-fold protocol, tables and figure.

    Parameters
    ----------
    section : mapping
        Unused (the data sets are ``config["real_data"]["rig"]``).
    outputs : mapping of str to path
        ``csv``, ``parquet``, ``provenance``, ``html`` (the summary), ``tidy``, ``tidy_csv``
        (the tidy rows; checksums and the tidy provenance go next to them) and ``figure``.
    config : mapping
        The whole config: ``real_data`` (optional), ``bootstrap``.

    Raises
    ------
    ValueError
        A data set is not valid (nothing is written then), or two have the same name.
    """
    data = [rig.load_rig(d) for d in data_dirs(config, "rig")]  # all validated first
    _unique_names(data, "rig")
    n_boot, level = _bootstrap(config)
    tidy = pd.concat([rig.run_rig(d, rig.K_FOLDS, SEED) for d in data], ignore_index=True)
    summary = rig.rig_summary(tidy, SEED, n_boot, level)
    note = (
        f"{rig.K_FOLDS}-fold cross-validation over the points (seed {SEED}); statistics over "
        f"the held-out points, {100 * level:.0f} % bootstrap intervals over folds."
    )
    _write(tidy, summary, outputs, config, "rig", "Real rig: held-out errors", note)
    rig_figure(tidy, outputs["figure"])


def run_stereo_table(section: Mapping, outputs: Mapping[str, str], config: Mapping) -> None:
    """The ``real_stereo`` job: every stereo directory, leave one pair out, tables, figure.

    Parameters and failures as :func:`run_rig_table` (the data sets are
    ``config["real_data"]["stereo"]``).
    """
    data = [stereo.load_stereo(d) for d in data_dirs(config, "stereo")]  # all validated first
    _unique_names(data, "stereo")
    n_boot, level = _bootstrap(config)
    tidy = pd.concat([stereo.run_stereo(d) for d in data], ignore_index=True)
    summary = stereo.stereo_summary(tidy, SEED, n_boot, level)
    note = (
        "Leave one pair out; statistics over the held-out corners (edges), "
        f"{100 * level:.0f} % bootstrap intervals over held-out pairs."
    )
    _write(tidy, summary, outputs, config, "stereo", "Real stereo: held-out boards", note)
    stereo_figure(tidy, outputs["figure"])


# --- figures -----------------------------------------------------------------------------------

#: Colour per method family, line style per variant, for the rig figure.
RIG_COLOUR = {
    "paper_dlt": "#d62728",
    "dlt_normalized": "#2ca02c",
    "dlt_gold_standard": "#8c564b",
    "opencv": "#1f77b4",
}
RIG_LOOK = {
    "raw": ("-", "o"),
    "undistorted": ("--", "s"),
    "none": ("-", "^"),
    "k1k2": ("--", "v"),
    "k1k2p1p2k3": (":", "D"),
}
STEREO_COLOUR = {
    "stereo_calibrate": "#1f77b4",
    "paper_dlt": "#d62728",
    "paper_dlt_undistorted": "#ff7f0e",
}
STEREO_MARKER = {"paper_3_2": "o", "opencv": "^", "midpoint": "X", "optimal": "*"}


def _per_unit_rms(tidy: pd.DataFrame, unit: str) -> pd.DataFrame:
    ok = tidy[~tidy["failed"]].copy()
    ok["sq"] = ok["value"] ** 2
    g = ok.groupby(["dataset", "method", "variant", "metric", unit], sort=False)["sq"].mean()
    return np.sqrt(g).rename("rms").reset_index()


_PLAIN = FuncFormatter(lambda v, _: f"{v:g}")
# minor ticks labelled at 2, 3 and 5 times a power of ten only, so that labels do not crowd
_MINOR = FuncFormatter(
    lambda v, _: f"{v:g}" if v > 0 and round(v / 10 ** np.floor(np.log10(v))) in (2, 3, 5) else ""
)


def _log_y(ax) -> None:
    """Log y axis with plain tick labels (0.05, not 5 x 10^-2)."""
    ax.set_yscale("log")
    ax.yaxis.set_major_formatter(_PLAIN)
    ax.yaxis.set_minor_formatter(_MINOR)
    ax.tick_params(axis="y", which="minor", labelsize=9)
    ax.grid(True, which="both", alpha=0.3)


def _save(fig, out) -> None:
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    atomic_write(Path(out), lambda tmp: fig.savefig(tmp, format="png", dpi=110))
    plt.close(fig)


def rig_figure(tidy: pd.DataFrame, out: str | os.PathLike) -> None:
    """Held-out reprojection and location RMS of every method, per fold, one row per data set."""
    rms = _per_unit_rms(tidy, "fold")
    datasets = list(dict.fromkeys(rms["dataset"]))
    fig, axes = plt.subplots(
        len(datasets), 2, figsize=(11, 4.2 * len(datasets) + 1.2), squeeze=False
    )
    for row, name in zip(axes, datasets, strict=True):
        for ax, metric, label in (
            (row[0], "reproj_px", "held-out reprojection RMS (px)"),
            (row[1], "loc_err_mm", "held-out location error RMS (mm)"),
        ):
            sub = rms[(rms["dataset"] == name) & (rms["metric"] == metric)]
            for (method, variant), g in sub.groupby(["method", "variant"], sort=False):
                ls, marker = RIG_LOOK.get(variant, ("-", "o"))
                ax.plot(
                    g["fold"] + 1,
                    g["rms"],
                    ls=ls,
                    marker=marker,
                    color=RIG_COLOUR.get(method, "grey"),
                    label=f"{method} / {variant}",
                )
            # the methods of each group overlap: say which group is which (the upper group's
            # label under its lines, the lower group's above them)
            groups = (
                ({"raw", "none"}, "no lens model", "min", 1 / 1.12, "top"),
                ({"undistorted", "k1k2", "k1k2p1p2k3"}, "with a lens model", "max", 1.12, "bottom"),
            )
            for variants, text, edge, factor, va in groups:
                y = sub[sub["variant"].isin(variants)]["rms"].agg(edge)
                if np.isfinite(y):
                    ax.text(
                        0.5,
                        y * factor,
                        text,
                        transform=ax.get_yaxis_transform(),
                        ha="center",
                        va=va,
                        fontsize=9,
                        color="0.3",
                    )
            _log_y(ax)
            ax.set_xlabel("fold (held-out points)")
            ax.set_ylabel(label)
            ax.set_title(f"{name}: {metric}")
            ax.set_xticks(sorted(sub["fold"].unique() + 1))
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=9, frameon=False)
    fig.suptitle("Real rig: every method's held-out error per fold (log scale)")
    fig.tight_layout(rect=(0, 0.14 / len(datasets), 1, 1))
    _save(fig, out)


def stereo_figure(tidy: pd.DataFrame, out: str | os.PathLike) -> None:
    """Rigid-fit RMS, spacing error and planarity of every held-out pair, every camera variant
    (colour) and triangulator (marker); one row per data set."""
    rms = _per_unit_rms(tidy, "pair")
    datasets = list(dict.fromkeys(rms["dataset"]))
    metrics = (
        ("grid_fit", "rigid-fit RMS"),
        ("spacing_err", "spacing error RMS"),
        ("planarity", "planarity RMS"),
    )
    fig, axes = plt.subplots(
        len(datasets), 3, figsize=(15, 4.4 * len(datasets) + 1.0), squeeze=False
    )
    for row, name in zip(axes, datasets, strict=True):
        unit = tidy[(tidy["dataset"] == name) & (tidy["metric"] == "grid_fit")]["unit"].iloc[0]
        pairs = list(dict.fromkeys(tidy[tidy["dataset"] == name]["pair"]))
        pos = {p: k for k, p in enumerate(pairs)}
        for ax, (metric, label) in zip(row, metrics, strict=True):
            sub = rms[(rms["dataset"] == name) & (rms["metric"] == metric)]
            for (method, variant), g in sub.groupby(["method", "variant"], sort=False):
                ax.plot(
                    g["pair"].map(pos),
                    g["rms"],
                    ls="-",
                    lw=0.8,
                    alpha=0.85,
                    marker=STEREO_MARKER.get(method, "o"),
                    ms=6 if method != "optimal" else 9,
                    color=STEREO_COLOUR.get(variant, "grey"),
                    mfc="none",
                )
            _log_y(ax)
            ax.set_xticks(range(len(pairs)))
            ax.set_xticklabels(pairs, rotation=60, fontsize=8)
            ax.set_xlabel("held-out pair")
            ax.set_ylabel(f"{label} ({unit}s)" if unit == "square" else f"{label} ({unit})")
            ax.set_title(f"{name}: {metric}")
    colour = [
        Line2D([], [], color=c, lw=2, label=f"cameras: {v}") for v, c in STEREO_COLOUR.items()
    ]
    marker = [
        Line2D([], [], color="k", ls="", marker=m, mfc="none", label=f"triangulation: {k}")
        for k, m in STEREO_MARKER.items()
    ]
    fig.legend(handles=colour + marker, loc="lower center", ncol=4, fontsize=9, frameon=False)
    fig.suptitle("Real stereo: every method's error on each held-out pair (log scale)")
    fig.tight_layout(rect=(0, 0.12 / len(datasets), 1, 1))
    _save(fig, out)


# --- findings ----------------------------------------------------------------------------------

#: Share of the paper's error above which the missing lens model is called "most of" it.
LENS_MOST = 0.5
#: Two RMS values whose bootstrap intervals overlap, or that differ by less than this
#: fraction, are called "as accurate as" each other.
SAME_TOL = 0.05
#: RMS values both below this (px, mm or board units) are rounding, equal whatever their ratio.
ROUNDING = 1e-9


def _row(t: pd.DataFrame, dataset, method, variant, metric) -> pd.Series:
    sel = t[
        (t["dataset"] == dataset)
        & (t["method"] == method)
        & (t["variant"] == variant)
        & (t["metric"] == metric)
    ]
    if len(sel) != 1:
        raise ValueError(f"findings: no row {dataset}/{method}/{variant}/{metric} in the table")
    return sel.iloc[0]


def _ci(r: pd.Series, unit: str | None = None) -> str:
    """An RMS with its bootstrap interval and unit, by the one number format (numbers.py)."""
    unit = r["unit"] if unit is None else unit
    unit = "squares" if unit == "square" else unit
    return fmt_quantity(r["rmse"], unit, r["rmse_lo"], r["rmse_hi"])


def _same(a: pd.Series, b: pd.Series) -> bool:
    if max(a["rmse"], b["rmse"]) <= ROUNDING:
        return True
    overlap = a["rmse_lo"] <= b["rmse_hi"] and b["rmse_lo"] <= a["rmse_hi"]
    return bool(overlap or abs(a["rmse"] - b["rmse"]) <= SAME_TOL * max(a["rmse"], b["rmse"]))


def real_rig_findings(inp) -> list[str]:
    """Findings of ``real_rig`` (the table ``inp.tables["real_rig"]``): the paper's DLT against
    the baselines on held-out points, and the share of its error that a lens model removes.

    Each sentence is one claim with at most three numbers (:mod:`eyebench.study.numbers`); the
    other methods' numbers are in the table. "As accurate as" is :func:`_same` (overlapping
    intervals or within :data:`SAME_TOL`); "most of" is a share above :data:`LENS_MOST`.
    """
    t = inp.tables["real_rig"]
    out = []
    for name in dict.fromkeys(t["dataset"]):
        raw = {
            m: _row(t, name, m, "raw", "reproj_px")
            for m in ("paper_dlt", "dlt_normalized", "dlt_gold_standard")
        }
        loc_raw = _row(t, name, "paper_dlt", "raw", "loc_err_mm")
        loc_und = _row(t, name, "paper_dlt", "undistorted", "loc_err_mm")
        cv_none = _row(t, name, "opencv", "none", "reproj_px")
        cv_loc = _row(t, name, "opencv", "k1k2", "loc_err_mm")
        linear_same = all(_same(raw["paper_dlt"], r) for r in raw.values()) and _same(
            raw["paper_dlt"], cv_none
        )
        out.append(
            f"On the real rig {name} (held-out points, cross-validation), the paper's DLT "
            f"(a34 = 1) reprojects to an RMS of {_ci(raw['paper_dlt'])} against "
            f"{_ci(raw['dlt_gold_standard'])} for the gold standard: "
            + (
                "it is as accurate as the textbook linear and non-linear methods."
                if linear_same
                else "it is not as accurate as the baselines."
            )
        )
        share = 1.0 - loc_und["rmse"] / loc_raw["rmse"]
        verdict = (
            "the missing lens model is most of the paper's real error"
            if share > LENS_MOST
            else "the missing lens model is not the larger part of the paper's real error"
        )
        out.append(
            f"Locating {name}'s held-out points from one image, the paper's DLT errs by "
            f"{_ci(loc_raw)} on raw pixels and {_ci(loc_und)} on undistorted ones "
            f"({fmt_percent(share)} less): {verdict}."
        )
        out.append(
            f"Once the lens model is removed on {name}, the paper's DLT locates to {_ci(loc_und)} "
            f"against OpenCV k1 k2's {_ci(cv_loc)}: "
            + (
                "the paper's method is as accurate as OpenCV's."
                if _same(loc_und, cv_loc)
                else "the paper's method is not as accurate as OpenCV's."
            )
        )
    return out


def real_stereo_findings(inp) -> list[str]:
    """Findings of ``real_stereo`` (``inp.tables["real_stereo"]``): the paper's whole section
    3 (its DLT, then eq. 3-2) against OpenCV's stereo pipeline on held-out pairs.

    Each sentence is one claim with at most three numbers (:mod:`eyebench.study.numbers`);
    spacing, planarity and training residuals are in the table. "As accurate as" is
    :func:`_same`.
    """
    t = inp.tables["real_stereo"]
    out = []
    for name in dict.fromkeys(t["dataset"]):
        cv = _row(t, name, "optimal", "stereo_calibrate", "grid_fit")
        eq = _row(t, name, "paper_3_2", "stereo_calibrate", "grid_fit")
        paper = _row(t, name, "paper_3_2", "paper_dlt", "grid_fit")
        und = _row(t, name, "paper_3_2", "paper_dlt_undistorted", "grid_fit")
        out.append(
            f"On the real stereo pairs {name} (held-out pairs, OpenCV's stereo calibration), the "
            f"paper's eq. (3-2) triangulates the board to a rigid-fit RMS of {_ci(eq)} against "
            f"{_ci(cv)} for the optimal method: "
            + (
                "with good cameras the paper's triangulation is as accurate as the optimal one."
                if _same(eq, cv)
                else "the paper's triangulation differs from the optimal one."
            )
        )
        ratio = paper["rmse"] / cv["rmse"]
        out.append(
            f"The paper's section 3 as written on {name} (its DLT per camera, then eq. 3-2, raw "
            f"pixels) gives {_ci(paper)}, {fmt_ratio(ratio)} OpenCV's pipeline."
        )
        out.append(
            f"On pixels undistorted by the training calibrations, the same method on {name} "
            f"gives {_ci(und)}"
            + (
                ", as accurate as OpenCV's pipeline: what the paper's method lacks on real "
                "images is a lens model, not a better DLT or triangulation."
                if _same(und, cv)
                else ", still not as accurate as OpenCV's pipeline."
            )
        )
    return out
