"""The real eye-in-hand study's job, table, figure and findings (issue 11, sections 1 and 4).

The experiment itself is :func:`eyebench.real.eye_in_hand.leave_one_view_out` (its docstring
has the protocol and the choice of frame), on every data set directory of the config's
``real_data: {eye_in_hand: [...]}`` (relative to the project root, absolute, or
``eyebench:<name>`` for a data set shipped inside the package, ``eyebench/data/<name>``;
default the project's own copy of the KUKA set, :data:`DEFAULT_DIRS`), each read and checked by
:func:`eyebench.real.eye_in_hand_data.load_eye_in_hand` before any of them is computed
(:func:`load_datasets`). :func:`run_table` runs them all and writes the tidy rows, the summary
and the figure. This module turns the tidy rows into

- :func:`summary_table`: one row per (dataset, handeye, variant, metric) with ``n``,
  ``n_failed``, ``failure_rate``, ``rmse``, ``mean``, ``median``, ``p95`` with percentile
  bootstrap intervals over the held-out views (:func:`eyebench.study.stats.summarize`, each
  group seeded by its identity), ``max`` and the most frequent failure reason;
- :func:`per_view_figure`: every method's error per held-out view, one panel per variant, and
  the chain's reprojection error against the calibration's RMS, and psi;
- :func:`findings_lines`: sentences whose every number is read from the summary table (and,
  when given, from the synthetic hand-eye study's summary).

The job also writes what each fold calibrated (the intrinsics, the training views' board poses
and the ``REPROJ(PARK)`` refinement with its covariance, :class:`FoldCalibration`) to the fold
file ``results/tidy/real_eye_in_hand_folds.npz`` (:func:`write_folds`: exact float64 arrays,
a checksum file, the data's file hashes, the folds and the code hash), which the
``uncertainty_real`` job reads (:func:`read_folds`) instead of calibrating the same folds again.
"""

from __future__ import annotations

import io
import json
import os
import zipfile
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from eyebench import real
from eyebench.real.eye_in_hand import (
    CALIBRATION,
    MAIN_METRIC,
    STUDY,
    VARIANTS,
    FoldCalibration,
    leave_one_view_out_with_folds,
)
from eyebench.real.eye_in_hand import HANDEYE_LABELS as METHODS
from eyebench.real.eye_in_hand_data import EyeInHandData, load_eye_in_hand
from eyebench.study.numbers import fmt_number, fmt_quantity, fmt_ratio
from eyebench.study.seeds import group_seed
from eyebench.study.stats import STATISTICS, summarize

__all__ = [
    "DEFAULT_DIRS",
    "SUMMARY_COLUMNS",
    "data_dirs",
    "findings_lines",
    "fold_scope",
    "load_datasets",
    "per_view_figure",
    "input_files",
    "read_folds",
    "run_table",
    "write_folds",
    "select_folds",
    "summary_table",
]

#: The default of ``real_data.eye_in_hand``: the project's own copy of the KUKA set.
DEFAULT_DIRS = real.DEFAULT_DIRS["eye_in_hand"]
#: Prefix of a data set shipped inside the package (``eyebench/data/<name>``).
PACKAGE_PREFIX = real.PACKAGE_PREFIX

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


def data_dirs(config: Mapping, root: str | os.PathLike = ".") -> list[Path]:
    """The data set directories of ``real_data.eye_in_hand`` (:func:`eyebench.real.data_dirs`):
    relative ones under ``root``, ``eyebench:<name>`` the package's ``eyebench/data/<name>``."""
    return real.data_dirs(config, "eye_in_hand", root)


def input_files(config: Mapping, check: bool = True, root: str | os.PathLike = ".") -> list[str]:
    """The files the study's job reads, each data set's three, after reading and checking every
    data set (the registry's ``inputs``: the workflow calls it while it builds its DAG, so that
    a bad data set stops the run before any job, naming the file and line).

    Parameters
    ----------
    config : mapping
        The experiment config.
    check : bool
        Read and check every data set (:func:`load_datasets`, about 0.3 s for the KUKA set);
        False: only each ``dataset.yaml`` is read, for the two file names.
    root : path-like
        The project root (the workflow's working directory, ``.``).

    Returns
    -------
    list of str
    """
    import yaml

    if check:
        load_datasets(config, root)
    out = []
    for d in data_dirs(config, root):
        meta = {}
        path = d / "dataset.yaml"
        if path.is_file():
            try:
                meta = yaml.safe_load(path.read_text()) or {}
            except yaml.YAMLError:
                meta = {}
        if not isinstance(meta, Mapping):
            meta = {}
        names = [
            "dataset.yaml",
            str(meta.get("poses", "RobotPosesVec.txt")),
            str(meta.get("corners", "corners.csv")),
        ]
        out += [str(d / n) for n in names]
    return out


def select_folds(n_views: int, folds: int | None) -> list[int]:
    """The held-out views: all (``folds`` None), else ``folds`` evenly spaced ones.

    Parameters
    ----------
    n_views : int
    folds : int or None
        >= 1.

    Returns
    -------
    list of int
        Increasing view indices.
    """
    if folds is None or folds >= n_views:
        return list(range(n_views))
    if isinstance(folds, bool) or not isinstance(folds, int) or folds < 1:
        raise ValueError(
            f"real_eye_in_hand.folds: expected a positive integer or null, got {folds!r}"
        )
    return sorted({int(round(v)) for v in np.linspace(0, n_views - 1, folds)})


def load_datasets(config: Mapping, root: str | os.PathLike = ".") -> list[EyeInHandData]:
    """Read and check every data set of the config, before anything is computed.

    Raises
    ------
    ValueError
        A data set's fault (file and line, :func:`load_eye_in_hand`), or two data sets with
        the same ``name``.
    """
    data = [load_eye_in_hand(d) for d in data_dirs(config, root)]
    seen: dict[str, Path] = {}
    for d in data:
        if d.name in seen:
            raise ValueError(
                f"real_data.eye_in_hand: {d.directory} and {seen[d.name]} have the same name "
                f"{d.name!r} (dataset.yaml); the tables tell data sets apart by it"
            )
        seen[d.name] = d.directory
    return data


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


_NCOLS = 3


def _variants(d: pd.DataFrame) -> list[str]:
    present = set(d["variant"])
    out = [v for v in _VARIANT_TITLE if v in present]
    return out + [v for v in VARIANTS if v in present and v not in _VARIANT_TITLE]


def _draw_dataset(axes, d: pd.DataFrame, dataset: str, colors) -> None:
    """The panels of one data set on ``axes`` (flat, at least len(variants) + 2)."""
    methods = _methods(d)
    variants = _variants(d)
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
        ax.set_title(f"{dataset}: {_VARIANT_TITLE.get(variant, variant)}", fontsize=9)
        ax.set_ylabel("held-out view error, mm (RMS)", fontsize=8)
    ax = axes[len(variants)]
    lines(ax, "chain_reproj_px", "")
    calib = d[(d["method"] == CALIBRATION) & (d["metric"] == "calib_rms_px")].sort_values("trial")
    ax.plot(calib["trial"], calib["value"], "k--", lw=1.2, label="calibration RMS")
    ax.set_yscale("log")
    ax.set_title(f"{dataset}: chain reprojection of the held-out view", fontsize=9)
    ax.set_ylabel("px (RMS)", fontsize=8)
    ax = axes[len(variants) + 1]
    lines(ax, "psi_deg", "")
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_title(f"{dataset}: camera roll psi (board frame)", fontsize=9)
    ax.set_ylabel("psi, deg", fontsize=8)
    panels = len(variants) + 2
    for ax in axes[panels:]:
        ax.set_visible(False)
    for ax in axes[:panels]:
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    for ax in axes[max(0, panels - _NCOLS) : panels]:
        ax.set_xlabel("held-out view", fontsize=8)


def per_view_figure(tidy: pd.DataFrame, path, datasets: Sequence[str] | None = None) -> None:
    """Every method's error per held-out view, one block of panels per data set (PNG).

    Per data set: one panel per variant (``loo_err_mm`` against the held-out view, one line
    per hand-eye method; the y scales differ: the printed formula is off by decimetres, the
    others by millimetres), the chain's reprojection error against the calibration's RMS
    (log scale), and the camera's roll psi.

    Parameters
    ----------
    tidy : pandas.DataFrame
        Rows of :func:`eyebench.real.eye_in_hand.leave_one_view_out`.
    path : path-like
    datasets : sequence of str or None
        Data set names (``sweep``) to draw; None: all, in the order of the rows.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tidy = tidy[tidy["study"] == STUDY]
    if datasets is None:
        datasets = list(dict.fromkeys(tidy["sweep"]))
    blocks = []
    for name in datasets:
        d = tidy[tidy["sweep"] == name]
        if d.empty:
            raise ValueError(f"per_view_figure: no rows of data set {name!r}")
        blocks.append((name, d, -(-(len(_variants(d)) + 2) // _NCOLS)))
    if not blocks:
        raise ValueError("per_view_figure: no rows of the real eye-in-hand study")
    nrows = sum(b[2] for b in blocks)
    fig, axes = plt.subplots(nrows, _NCOLS, figsize=(13.0, 3.0 * nrows + 0.6), squeeze=False)
    colors = plt.get_cmap("tab10")
    row = 0
    for name, d, n in blocks:
        block = axes[row : row + n].ravel()
        for ax in block[1:]:
            ax.sharex(block[0])
        _draw_dataset(block, d, name, colors)
        row += n
    handles, labels = axes.ravel()[0].get_legend_handles_labels()
    handles.append(plt.Line2D([], [], color="k", ls="--", lw=1.2))
    labels.append("calibration RMS")
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8, frameon=False)
    fig.suptitle(
        "Real eye-in-hand data, leave one view out: error of every hand-eye method per held-out "
        "view (x: failed)",
        fontsize=10,
    )
    fig.tight_layout(rect=(0.0, 0.6 / (3.0 * nrows + 0.6), 1.0, 1.0))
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


def _synthetic_line(
    s_real: pd.DataFrame,
    dataset: str,
    methods: Sequence[str],
    handeye_summary: pd.DataFrame,
    sigma: float,
) -> list[str] | None:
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
    return [
        f"The synthetic hand-eye study's nearest matched corner noise is calib_sigma_px = "
        f"{fmt_quantity(x, 'px')} against {fmt_quantity(sigma, 'px')} per coordinate here (its "
        f"other conditions nominal; its own camera, board and robot poses).",
        f"There it predicts a median OpenCV seam error of at most "
        f"{fmt_quantity(pred.max(), 'mm')} over the methods; the real robot's is "
        f"{fmt_number(ratio.min())} to {fmt_ratio(ratio.max())} as much: the synthetic robot's "
        f"only pose error is its joint-angle noise.",
    ]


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
        failed = [m for m in methods if _get(sd, dataset, m, "opencv", MAIN_METRIC, "n_failed") > 0]
        lines.append(
            f"{dataset}: leaving each of the {fmt_quantity(n, 'views')} out in turn, the OpenCV "
            f"route with {best}, the best hand-eye method, locates the held-out view's corners "
            f"on the board plane with a median RMS error of {fmt_quantity(cv[best], 'mm', lo, hi)}."
        )
        if failed:
            lines.append(
                f"On {dataset}, {', '.join(failed)} "
                f"{'fails' if len(failed) == 1 else 'fail'} on some folds (column n_failed)."
            )
        corr, und = med("paper/corrected"), med("paper/corrected_undistorted")
        psi0u = med("paper/corrected_psi0_undistorted")
        psi_med = med("", "abs_psi_deg")
        printed = med("paper/printed")
        printed_base = med("paper/printed_robot_base")
        lines.append(
            f"Without a lens model, the paper's corrected formula on {dataset}'s raw pixels errs "
            f"by a median {fmt_quantity(corr[best], 'mm')} ({best}) against "
            f"{fmt_quantity(und[best], 'mm')} on undistorted pixels."
        )
        lines.append(
            f"psi = 0 (eq. 2-1) costs {fmt_quantity(psi0u[best] - und[best], 'mm')} on "
            f"{dataset}'s undistorted pixels ({best}), the camera being rolled by a median "
            f"{fmt_quantity(psi_med[best], 'deg')} against the board's rows."
        )
        lines.append(
            f"The printed formula (erratum E8) errs on {dataset} by "
            f"{fmt_quantity(printed[best], 'mm')} with the board frame as the paper's base and "
            f"{fmt_quantity(printed_base[best], 'mm')} with the robot's base: its line passes "
            f"through the chosen frame's origin, so its error depends on that choice."
        )
        chain = med("", "chain_reproj_px")
        scatter_mm = med("", "board_scatter_mm")
        scatter_deg = med("", "board_scatter_deg")
        lines.append(
            f"The robot's own pose error on {dataset}: through the chain (robot pose, mount, "
            f"board pose in base) the held-out corners reproject with a median RMS of up to "
            f"{fmt_quantity(chain.max(), 'px')}, {fmt_ratio(chain.max() / rms)} the "
            f"calibration's {fmt_quantity(rms, 'px')}."
        )
        lines.append(
            f"The board's pose in base, one per training view of {dataset}, scatters by up to "
            f"{fmt_quantity(scatter_mm.max(), 'mm')} and {fmt_quantity(scatter_deg.max(), 'deg')} "
            f"(RMS about the mean, median over folds); synthetic data has neither."
        )
        if handeye_summary is not None:
            more = _synthetic_line(sd, dataset, methods, handeye_summary, rms / np.sqrt(2.0))
            if more:
                lines += more
    return lines


def _data_hashes(datasets: Sequence[EyeInHandData]) -> dict:
    """Each data set's name -> the SHA-256 of every file of its directory (not their paths,
    which depend on where the project lies)."""
    from eyebench.study.tidy import file_sha256

    return {
        d.name: {p.name: file_sha256(p) for p in sorted(d.directory.iterdir()) if p.is_file()}
        for d in datasets
    }


def _scope(config: Mapping, data: Mapping, folds: int | None) -> dict:
    """What determines the study's files: the data (:func:`_data_hashes`), the folds and the
    bootstrap."""
    return {
        "base_seed": config.get("base_seed"),
        "bootstrap": config.get("bootstrap"),
        "real_data": {"eye_in_hand": data},
        "real_eye_in_hand": {"folds": folds},
    }


def fold_scope(datasets: Sequence[EyeInHandData], folds: int | None) -> dict:
    """What determines the fold file: each data set's file hashes and the ``folds`` setting."""
    return {
        "real_data": {"eye_in_hand": _data_hashes(datasets)},
        "real_eye_in_hand": {"folds": folds},
    }


#: Format tag of the fold file (:func:`write_folds`).
FOLDS_FORMAT = "eyebench real_eye_in_hand folds 1"
#: The arrays of a fold that succeeded, as stored, and their shapes (``V``: views of the set).
_FOLD_ARRAYS = ("K", "dist", "rms", "board2cam", "cam2flange", "board2base", "cov")
_ZIP_TIME = (1980, 1, 1, 0, 0, 0)  # fixed member times: the same folds give the same bytes


def write_folds(
    folds: Mapping[str, Sequence[FoldCalibration]], path: str | os.PathLike, scope: Mapping
) -> None:
    """Write every data set's fold calibrations to ``path`` (an ``.npz``), then its checksum.

    An uncompressed NumPy ``.npz`` archive (``numpy.load`` reads it): ``index.json`` (format
    tag, ``scope``, the provenance record with this module's code hash, and per fold its
    data set, held-out view and failure reason), and per fold that succeeded its arrays
    ``<k>_<name>.npy`` (:class:`FoldCalibration`'s ``K``, ``dist``, ``rms``, ``board2cam``,
    ``cam2flange``, ``board2base``, ``cov``) in their own dtype, so that they read back bit for
    bit. Member times are fixed: the same folds give the same bytes.

    Parameters
    ----------
    folds : mapping of str to sequence of FoldCalibration
        Data set name -> its folds.
    path : path-like
    scope : mapping
        :func:`fold_scope` of the data sets and the folds setting.
    """
    from eyebench.study.tidy import atomic_write, provenance, write_checksum

    flat = [(name, f) for name, fs in folds.items() for f in fs]
    index = {
        "format": FOLDS_FORMAT,
        "scope": scope,
        "provenance": provenance(scope, code=[__name__]),
        "folds": [{"dataset": name, "view": int(f.view), "reason": f.reason} for name, f in flat],
    }

    def write(tmp: Path) -> None:
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_STORED) as z:
            text = json.dumps(index, sort_keys=True, indent=1, default=str)
            z.writestr(zipfile.ZipInfo("index.json", _ZIP_TIME), text.encode("utf-8"))
            for k, (_, f) in enumerate(flat):
                if not f.ok:
                    continue
                for name in _FOLD_ARRAYS:
                    buf = io.BytesIO()
                    np.lib.format.write_array(buf, np.asarray(getattr(f, name)), allow_pickle=False)
                    z.writestr(zipfile.ZipInfo(f"{k}_{name}.npy", _ZIP_TIME), buf.getvalue())

    atomic_write(Path(path), write)
    write_checksum(path)


def _fold_shapes(n_views: int) -> dict[str, tuple[int, ...]]:
    return {
        "K": (3, 3),
        "rms": (),
        "board2cam": (n_views - 1, 4, 4),
        "cam2flange": (4, 4),
        "board2base": (4, 4),
        "cov": (12, 12),
    }


def read_folds(
    path: str | os.PathLike, datasets: Sequence[EyeInHandData], folds: int | None
) -> dict[str, dict[int, FoldCalibration]]:
    """The fold calibrations of :func:`write_folds`, checked against the data and the code.

    Parameters
    ----------
    path : path-like
        The fold file.
    datasets : sequence of EyeInHandData
        The data sets the caller works on (:func:`load_datasets`).
    folds : int or None
        The ``real_eye_in_hand.folds`` setting the caller works with.

    Returns
    -------
    dict
        Data set name -> held-out view -> :class:`FoldCalibration`, every view of
        :func:`select_folds`.

    Raises
    ------
    ValueError
        Naming ``path``: it fails its checksum (damaged, or no checksum file), is not a fold
        file, was computed from other data or another ``folds`` setting, or by other code (its
        code hash), or lacks a fold or an array of the expected shape and dtype.
    """
    from eyebench._code import code_sha256
    from eyebench.study.tidy import _differences, verify_checksum

    where = os.fspath(path)
    rebuild = (
        "rebuild it: rerun snakemake (the real_eye_in_hand job reruns when its data, folds or "
        "code change) or snakemake --forcerun table_real_eye_in_hand"
    )
    verify_checksum(path)
    try:
        with zipfile.ZipFile(path) as z:
            index = json.loads(z.read("index.json").decode("utf-8"))
            if not isinstance(index, dict) or index.get("format") != FOLDS_FORMAT:
                raise ValueError(f"format tag is not {FOLDS_FORMAT!r}")
            arrays = {}
            for k, entry in enumerate(index["folds"]):
                if entry["reason"]:
                    continue
                for name in _FOLD_ARRAYS:
                    with z.open(f"{k}_{name}.npy") as fh:
                        arrays[k, name] = np.lib.format.read_array(fh, allow_pickle=False)
    except (zipfile.BadZipFile, KeyError, TypeError, ValueError, OSError) as exc:
        raise ValueError(
            f"{where}: not a fold file of the real_eye_in_hand study ({type(exc).__name__}: "
            f"{exc}); {rebuild}"
        ) from None
    diff = _differences(fold_scope(datasets, folds), index.get("scope") or {})
    if diff:
        raise ValueError(
            f"{where}: computed from other data or folds than this config's ({'; '.join(diff)}); "
            f"{rebuild}"
        )
    code = code_sha256([__name__])
    if (index.get("provenance") or {}).get("code_sha256") != code:
        raise ValueError(
            f"{where}: computed by other code (its code_sha256 is not {code}); {rebuild}"
        )
    by_name = {d.name: d for d in datasets}
    out: dict[str, dict[int, FoldCalibration]] = {name: {} for name in by_name}
    for k, entry in enumerate(index["folds"]):
        name, view = entry["dataset"], int(entry["view"])
        if name not in by_name:
            raise ValueError(f"{where}: fold {k} belongs to data set {name!r}, not in the config")
        if entry["reason"]:
            out[name][view] = FoldCalibration(view, str(entry["reason"]))
            continue
        got = {a: arrays[k, a] for a in _FOLD_ARRAYS}
        for a, shape in _fold_shapes(by_name[name].n_views).items():
            if got[a].shape != shape or got[a].dtype != np.float64:
                raise ValueError(
                    f"{where}: fold {k} ({name}, view {view}): {a} has shape {got[a].shape} and "
                    f"dtype {got[a].dtype}, expected {shape} float64; {rebuild}"
                )
        if got["dist"].size != 5 or got["dist"].dtype != np.float64:
            raise ValueError(
                f"{where}: fold {k} ({name}, view {view}): dist has {got['dist'].size} "
                f"{got['dist'].dtype} terms, expected 5 float64; {rebuild}"
            )
        got["rms"] = float(got["rms"])
        out[name][view] = FoldCalibration(view, "", **got)
    for d in datasets:
        missing = sorted(set(select_folds(d.n_views, folds)) - set(out[d.name]))
        if missing:
            raise ValueError(
                f"{where}: no fold of {d.name} for held-out view(s) {missing}; {rebuild}"
            )
    return out


def run_table(section: Mapping, outputs: Mapping[str, str], config: Mapping) -> pd.DataFrame:
    """The study's one job: every data set through the protocol, then its files.

    Every data set is read and checked first (:func:`load_datasets`), so a fault in the
    second stops the job before the first is computed.

    Parameters
    ----------
    section : mapping
        The ``real_eye_in_hand`` section: ``folds`` (:func:`select_folds`; the data sets are
        in ``config["real_data"]``).
    outputs : mapping of str to path
        ``tidy`` (parquet, with its checksum, CSV copy ``tidy_csv`` and provenance sidecar),
        ``csv`` and ``parquet`` (the summary table, each with its checksum), ``provenance``
        (JSON), ``html``, ``figure`` (PNG, :func:`per_view_figure`), and ``folds`` (the fold
        file, :func:`write_folds`, with its checksum; optional).
    config : mapping
        The whole experiment config (``real_data``, ``bootstrap``, ``base_seed``).

    Returns
    -------
    pandas.DataFrame
        The summary table.
    """
    from eyebench.study.aggregate import to_html
    from eyebench.study.tidy import (
        provenance,
        write_checksum,
        write_csv,
        write_json,
        write_parquet,
        write_text,
        write_tidy,
    )

    datasets = load_datasets(config)
    folds = (section or {}).get("folds")
    runs = [
        leave_one_view_out_with_folds(d, views=select_folds(d.n_views, folds)) for d in datasets
    ]
    tidy = pd.concat([rows for rows, _ in runs], ignore_index=True)
    data = _data_hashes(datasets)
    if "folds" in outputs:
        scope = {"real_data": {"eye_in_hand": data}, "real_eye_in_hand": {"folds": folds}}
        write_folds(
            {d.name: fs for d, (_, fs) in zip(datasets, runs, strict=True)}, outputs["folds"], scope
        )
    prov = provenance(_scope(config, data, folds), code=[__name__])
    write_tidy(tidy, outputs["tidy"], outputs.get("tidy_csv"), prov=prov)
    boot = config.get("bootstrap", {})
    summary = summary_table(
        tidy,
        int(boot.get("n_resamples", 1000)),
        float(boot.get("level", 0.95)),
        int(config.get("base_seed", 0)),
    )
    write_csv(summary, outputs["csv"])
    write_checksum(outputs["csv"])
    write_parquet(summary, outputs["parquet"], prov)
    write_checksum(outputs["parquet"])
    if "provenance" in outputs:
        write_json(prov, outputs["provenance"])
    shown = _readable(summary)
    write_text(
        to_html(shown, "Real eye-in-hand data: leave one view out", _TABLE_NOTE), outputs["html"]
    )
    per_view_figure(tidy, outputs["figure"], [d.name for d in datasets])
    return summary


def _readable(summary: pd.DataFrame) -> pd.DataFrame:
    """Display version of the summary: statistics with their intervals in brackets."""
    from eyebench.study.aggregate import fmt

    rows = []
    for _, r in summary.iterrows():
        row = {c: r[c] for c in KEY}
        row["n"] = int(r["n"])
        row["failed"] = int(r["n_failed"])
        for st in ("median", "rmse", "p95"):
            row[st] = f"{fmt(r[st])} [{fmt(r[f'{st}_lo'])}, {fmt(r[f'{st}_hi'])}]"
        row["max"] = fmt(r["max"])
        rows.append(row)
    return pd.DataFrame(rows)


_TABLE_NOTE = (
    "One row per (data set, hand-eye method, variant, metric); statistics over the held-out "
    "views (n), 95 % percentile-bootstrap intervals. loo_err_mm: RMS over a held-out view's "
    "corners of the 3D error on the board plane, mm."
)
