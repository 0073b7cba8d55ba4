"""From tidy trial rows to summary tables: merge chunks, summarise, render, headline.

Summaries are per (study, sweep, x, method, variant, metric) over the trials; statistics skip
failed trials and the failure rate says how many there were (:func:`eyebench.study.stats
.summarize`). A pseudo-method ``crlb`` carries the Cramer-Rao bound of a metric; every other
method of the same (study, sweep, x, metric) gets ``crlb_rmse`` and
``efficiency = rmse / crlb_rmse`` from it (as :func:`eyebench.bounds.efficiency`: 1 for an
efficient estimator, larger otherwise). Bootstrap generators are seeded from the
group's identity (:func:`eyebench.study.seeds.group_seed`), so the tables are deterministic.
"""

from __future__ import annotations

import html
import os
from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from eyebench.study.plan import chunk_code_sha256
from eyebench.study.registry import study as registered
from eyebench.study.seeds import group_seed
from eyebench.study.stats import STATISTICS, crlb_efficiency, summarize
from eyebench.study.tidy import (
    config_hash,
    config_scope,
    provenance,
    read_provenance,
    read_tidy,
    sidecar_path,
    verify_checksum,
    write_checksum,
    write_csv,
    write_json,
    write_parquet,
    write_text,
    write_tidy,
)

GROUP = ["study", "sweep", "x", "method", "variant", "metric"]
BOUND_METHOD = "crlb"

#: Columns of a summary table, in order.
SUMMARY_COLUMNS = [
    *GROUP,
    "n",
    "n_failed",
    "failure_rate",
    "rmse",
    "rmse_lo",
    "rmse_hi",
    "mean",
    "mean_lo",
    "mean_hi",
    "median",
    "median_lo",
    "median_hi",
    "p95",
    "p95_lo",
    "p95_hi",
    "max",
    "crlb_rmse",
    "efficiency",
    "top_reason",
]


def _expected_hash(config: Mapping | None, paths: Sequence) -> str | None:
    """The config hash the chunk or tidy files of a study must carry, or None without a config."""
    if config is None:
        return None
    return config_hash(config_scope(config, _study_of(paths[0])))


def _study_of(path: str | os.PathLike) -> str:
    """The study of a chunk or tidy file (its first row's)."""
    study = pd.read_parquet(path, columns=["study"])["study"]
    if study.empty:
        raise ValueError(f"{os.fspath(path)}: no rows, so no study to check the config of")
    return str(study.iloc[0])


def merge_chunks(
    paths: Sequence[str | os.PathLike],
    parquet: str | os.PathLike,
    csv: str | os.PathLike,
    config: Mapping | None = None,
) -> pd.DataFrame:
    """Concatenate a study's chunk files into its tidy table (parquet + CSV + provenance).

    Every chunk is verified on read (checksum, provenance; :func:`eyebench.study.tidy
    .read_tidy`): a damaged chunk, chunks of different provenance, or (with ``config``) chunks
    computed from another version of the study's config raise ``ValueError`` naming the file.
    The merged table keeps the chunks' common provenance record.

    Parameters
    ----------
    paths : sequence of path-like
        Chunk parquet files. Checksum files (``.sha256``) among them are skipped: the workflow
        lists them as inputs of the merge so that a repaired chunk makes the merge rerun.
    parquet, csv : path-like
        Destinations.
    config : mapping or None
        The whole experiment config; the chunks must carry the hash of its scope for the study
        (:func:`eyebench.study.tidy.config_scope`).

    Returns
    -------
    pandas.DataFrame
        The merged table, sorted by sweep, x, method, variant, metric, trial.
    """
    paths = [p for p in paths if not os.fspath(p).endswith(".sha256")]
    if not paths:
        raise ValueError("paths: expected at least one chunk file")
    for path in paths:  # before _expected_hash parses the first file
        verify_checksum(path)
    code = None if config is None else chunk_code_sha256(_study_of(paths[0]))
    df = read_tidy(
        paths, expect_config_sha256=_expected_hash(config, paths), expect_code_sha256=code
    )
    df = df.sort_values(["sweep", "x", "method", "variant", "metric", "trial"], kind="stable")
    df = df.reset_index(drop=True)
    dup = df.duplicated(["study", "sweep", "x", "method", "variant", "metric", "trial"])
    if dup.any():
        raise ValueError(f"merge_chunks: {int(dup.sum())} duplicated (trial, metric) rows")
    write_tidy(df, parquet, csv, prov=read_provenance(paths[0]))
    return df


def summarize_tidy(df: pd.DataFrame, n_boot: int, level: float, base_seed: int) -> pd.DataFrame:
    """Summary statistics of every (study, sweep, x, method, variant, metric) group.

    Parameters
    ----------
    df : pandas.DataFrame
        Tidy rows (see :mod:`eyebench.study.tidy`).
    n_boot : int
        Bootstrap resamples per interval.
    level : float
        Confidence level.
    base_seed : int
        Seeds the bootstrap of each group (with the group's identity).

    Returns
    -------
    pandas.DataFrame
        Columns :data:`SUMMARY_COLUMNS`.
    """
    out = []
    for key, g in df.groupby(GROUP, sort=True):
        ident = dict(zip(GROUP, key, strict=True))
        rng = np.random.default_rng(group_seed(int(base_seed), "bootstrap", *key))
        s = summarize(g["value"].to_numpy(), g["failed"].to_numpy(), rng, n_boot, level)
        s["top_reason"] = ""
        if s["n_failed"]:  # the selection costs more than the statistics: only when needed
            reasons = g.loc[g["failed"], "reason"]
            s["top_reason"] = reasons.value_counts().index[0] if len(reasons) else ""
        out.append({**ident, **s})
    summary = pd.DataFrame(out)
    summary["crlb_rmse"] = np.nan
    summary["efficiency"] = np.nan
    bound = summary[summary["method"] == BOUND_METHOD].set_index(["study", "sweep", "x", "metric"])[
        "rmse"
    ]
    for i, row in summary.iterrows():
        key = (row["study"], row["sweep"], row["x"], row["metric"])
        if row["method"] == BOUND_METHOD or key not in bound.index:
            continue
        b = float(bound.loc[key])
        summary.at[i, "crlb_rmse"] = b
        summary.at[i, "efficiency"] = crlb_efficiency(b, float(row["rmse"]))
    return summary[SUMMARY_COLUMNS]


def method_label(method: str, variant: str) -> str:
    """``paper/printed``, ``opencv``: the label of a (method, variant) in tables and figures."""
    return f"{method}/{variant}" if variant else method


def fmt(v: float, digits: int = 3) -> str:
    """A number with ``digits`` significant digits by the report's one rule
    (:func:`eyebench.study.numbers.fmt_number`: ``1650``, ``0.0726``, ``1.2 × 10⁻¹²``, ``—``)."""
    from eyebench.study.numbers import fmt_number

    return fmt_number(v, digits)


def readable(summary: pd.DataFrame) -> pd.DataFrame:
    """A display version of a summary table: one column per statistic, CIs in brackets."""
    rows = []
    for _, r in summary.iterrows():
        row = {
            "sweep": r["sweep"],
            "x": fmt(r["x"], 4),
            "method": method_label(r["method"], r["variant"]),
            "metric": r["metric"],
            "n": int(r["n"]),
            "failed": fmt(100.0 * r["failure_rate"], 3) + " %",
        }
        for s in STATISTICS:
            row[s] = f"{fmt(r[s])} [{fmt(r[f'{s}_lo'])}, {fmt(r[f'{s}_hi'])}]"
        row["max"] = fmt(r["max"])
        row["CRLB rmse"] = fmt(r["crlb_rmse"])
        row["efficiency"] = fmt(r["efficiency"])
        rows.append(row)
    return pd.DataFrame(rows)


_CSS = (
    "body{font-family:sans-serif;font-size:13px;margin:1em}"
    "table{border-collapse:collapse}th,td{border:1px solid #ccc;padding:2px 6px;"
    "text-align:right;white-space:nowrap}th{background:#eee}tr:nth-child(even){background:#fafafa}"
)


def to_html(df: pd.DataFrame, title: str, note: str = "") -> str:
    """A self-contained HTML page with one table."""
    body = df.to_html(index=False, border=0, escape=True)
    return (
        f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
        f"<style>{_CSS}</style></head><body><h3>{html.escape(title)}</h3>"
        f"<p>{html.escape(note)}</p>{body}</body></html>\n"
    )


TABLE_NOTE = (
    "Statistics over the trials that did not fail, with 95 % percentile-bootstrap intervals "
    "in brackets; 'failed' is the share of failed trials; "
    "efficiency = rmse / CRLB rmse (1 = efficient)."
)


def study_tables(
    tidy: str | os.PathLike,
    csv: str | os.PathLike,
    parquet: str | os.PathLike,
    html_path: str | os.PathLike,
    config: Mapping,
) -> pd.DataFrame:
    """Summary table of one study: CSV (full precision), parquet and HTML (readable).

    The summary is the study's registered one (:attr:`eyebench.study.registry.Study.summary`,
    by default :func:`summarize_tidy`).

    Parameters
    ----------
    tidy : path-like
        The study's tidy parquet (verified on read; it must carry the hash of the study's config
        scope).
    csv, parquet, html_path : path-like
        Destinations (CSV and parquet with their checksum files).
    config : mapping
        The whole experiment config (``bootstrap``, ``base_seed``, the study's section); the
        summary's provenance hashes the study's scope with ``bootstrap``.

    Returns
    -------
    pandas.DataFrame
        The summary (columns :data:`SUMMARY_COLUMNS`).
    """
    verify_checksum(tidy)  # before _study_of parses it
    df = read_tidy(
        tidy,
        expect_config_sha256=_expected_hash(config, [tidy]),
        expect_code_sha256=chunk_code_sha256(_study_of(tidy)),
    )
    boot = config["bootstrap"]
    study = str(df["study"].iloc[0])
    summary = registered(study).summarize(
        df, int(boot["n_resamples"]), float(boot["level"]), int(config["base_seed"])
    )
    write_csv(summary, csv)
    write_checksum(csv)
    prov = provenance(config_scope(config, study, bootstrap=True), code=__name__)
    write_parquet(summary, parquet, prov)
    write_checksum(parquet)
    entry = registered(study)
    title = f"{entry.title} (study {study}): summary"
    write_text(to_html(entry.display(summary), title, entry.table_note or TABLE_NOTE), html_path)
    return summary


def read_summary(path: str | os.PathLike) -> pd.DataFrame:
    """A summary CSV, verified against its checksum file, with empty variants kept as ''."""
    verify_checksum(path)
    s = pd.read_csv(path, keep_default_na=False, na_values=[""])
    s["variant"] = s["variant"].astype("string").fillna("").astype(str)
    s["top_reason"] = s["top_reason"].astype("string").fillna("").astype(str)
    return s


def headline(
    tables: Sequence[str | os.PathLike],
    csv: str | os.PathLike,
    html_path: str | os.PathLike,
    config: Mapping,
) -> pd.DataFrame:
    """All methods of every study at the study's representative condition (config ``headline``).

    Parameters
    ----------
    tables : sequence of path-like
        The per-study summary CSVs (each verified against its checksum file).
    csv, html_path : path-like
        Destinations; the provenance record goes to :func:`eyebench.study.tidy.sidecar_path`
        ``(csv)`` (its config hash covers ``base_seed``, ``bootstrap`` and the studies' sections).
    config : mapping

    Returns
    -------
    pandas.DataFrame
        The selected summary rows.
    """
    picked = []
    for path in tables:
        s = read_summary(path)
        study = str(s["study"].iloc[0])
        if not registered(study).in_headline:
            continue
        h = config[study]["headline"]
        sel = s[(s["sweep"] == h["sweep"]) & np.isclose(s["x"], float(h["x"]), rtol=1e-12, atol=0)]
        if sel.empty:
            raise ValueError(f"headline: no rows for {study} at {h['sweep']} = {h['x']}")
        picked.append(sel)
    out = pd.concat(picked, ignore_index=True)
    write_csv(out, csv)
    studies = sorted(set(out["study"]))
    scope = {k: config[k] for k in ("base_seed", "bootstrap", *studies)}
    write_json(provenance(scope, code=__name__), sidecar_path(csv))
    shown = readable(out)
    shown.insert(0, "study", out["study"].to_numpy())
    write_text(
        to_html(
            shown, "Headline: every method at each study's representative condition", TABLE_NOTE
        ),
        html_path,
    )
    return out
