"""The report's first page: the verdict table and the method ranking, as files and sentences.

- :func:`write_verdicts`: ``results/tables/verdicts.csv`` (full precision) and ``.html`` (one
  row per claim, the verdict coloured, the deciding number with its interval and the threshold
  next to it, links to the figure and to the errata table, which the page carries below);
- :func:`write_ranking`: ``results/tables/ranking.csv`` and ``.html`` (per task: the sentence
  of :func:`eyebench.study.ranking.advice`, then the ranking with its failure rates);
- :func:`verdict_findings`, :func:`advice_findings`: the same as findings sentences (at most
  three numbers each) for the top of the findings page.

Links: ``hrefs`` maps a path under ``results/`` (``figures/dlt/origin_depth_mm.png``) to the
address it has where the page is read; the workflow passes ``snakemake.report_href`` ones for
the zip report, and without an entry the link is relative to ``results/tables/``.
"""

from __future__ import annotations

import html
import os
import re
from collections.abc import Mapping, Sequence

import pandas as pd

from eyebench.study import ranking, verdicts
from eyebench.study.numbers import (
    MAX_NUMBERS,
    Finding,
    count_numbers,
    fmt_number,
    fmt_percent,
    fmt_rank,
)
from eyebench.study.tidy import provenance, sidecar_path, write_csv, write_json, write_text

#: The tables besides the summaries that the verdicts and the ranking read, by their registry
#: names (:func:`eyebench.study.registry.table_paths`), when the workflow has them.
OTHER_TABLES = ("zero_cases", "real_eye_in_hand", "real_rig", "real_stereo")

_CSS = (
    "body{font-family:sans-serif;font-size:13px;margin:1em;max-width:1400px}"
    "table{border-collapse:collapse;margin-bottom:1.5em}"
    "th,td{border:1px solid #ccc;padding:3px 6px;text-align:left;vertical-align:top}"
    "th{background:#eee}td.num{text-align:right;white-space:nowrap}"
    ".holds{background:#d9f2d9}.cond{background:#fff2cc}.wrong{background:#f8d0d0}"
    ".nm{background:#eee}p.advice{font-size:14px;margin:0.3em 0 0.6em 0}"
)
_VERDICT_CLASS = {
    "holds": "holds",
    "holds with a condition": "cond",
    "wrong": "wrong",
    "not measured": "nm",
}


def _page(title: str, body: str) -> str:
    return (
        f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
        f"<style>{_CSS}</style></head><body><h2>{html.escape(title)}</h2>{body}</body></html>\n"
    )


def figure_items(targets: Sequence[str]) -> dict[str, tuple[str, str]]:
    """The report items of the verdicts' figures (and tables) among a run's ``targets``.

    Returns
    -------
    dict
        ``figures/dlt/origin_depth_mm.png -> ("results/figures/dlt", "origin_depth_mm.png")``
        for a figure inside a study's figure directory, ``-> (path, "")`` for a figure that is
        an item of its own; figures this run does not draw are left out.
    """
    targets = set(targets)
    out = {}
    for c in verdicts.CLAIMS:
        if not c.figure:
            continue
        path = "results/" + c.figure
        parent, child = os.path.dirname(path), os.path.basename(path)
        if path in targets:
            out[c.figure] = (path, "")
        elif parent in targets:
            out[c.figure] = (parent, child)
    return out


def report_hrefs(items: Mapping[str, Sequence[str]], report_href) -> dict[str, str]:
    """Addresses of :func:`figure_items` in the report (``snakemake.report_href``)."""
    out = {}
    for path, (item, child) in items.items():
        href = report_href(item)
        out[path] = str(href.child_path(child) if child else href)
    return out


def _href(path: str, hrefs: Mapping[str, str] | None) -> str:
    if hrefs and path in hrefs:
        return str(hrefs[path])
    return "../" + path if not path.startswith("tables/") else path[len("tables/") :]


def read_errata(path: str | os.PathLike | None) -> pd.DataFrame:
    """The errata table of ``docs/paper-errata.md`` (E1-E7 rows and the E8 section).

    Returns
    -------
    pandas.DataFrame
        Columns ``id``, ``where``, ``printed``, ``implemented``, ``test``; empty if ``path`` is
        None or missing.
    """
    cols = ["id", "where", "printed", "implemented", "test"]
    if path is None or not os.path.exists(path):
        return pd.DataFrame(columns=cols)
    rows = []
    with open(path, encoding="utf-8") as fh:
        text = fh.read()
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 5 and re.fullmatch(r"E\d+", cells[0]):
            rows.append(dict(zip(cols, cells, strict=True)))
    for m in re.finditer(r"^## (E\d+): (.+)$", text, flags=re.MULTILINE):
        rows.append(
            {
                "id": m.group(1),
                "where": "eqs. (2-2)-(2-8)",
                "printed": m.group(2),
                "implemented": "kept as variant 'printed'; 'corrected' is the ray from the lens",
                "test": "tests/test_paper_eye_in_hand.py (closed form of the difference)",
            }
        )
    return pd.DataFrame(rows, columns=cols)


def _code(text: str) -> str:
    """Escape, then markdown's ``code`` as <code>code</code>."""
    return re.sub(r"`([^`]+)`", r"<code>\1</code>", html.escape(text))


def verdicts_html(table: pd.DataFrame, errata: pd.DataFrame, hrefs=None) -> str:
    """The verdict page: one row per claim, then the errata table it links to."""
    head = (
        "<tr><th>claim</th><th>the paper says</th><th>verdict</th><th>deciding number "
        "(synthetic)</th><th>real data</th><th>it holds</th><th>decided by</th>"
        "<th>figure</th><th>errata</th></tr>"
    )
    body = []
    for _, r in table.iterrows():
        cls = _VERDICT_CLASS.get(r["verdict"], "")
        fig = (
            f"<a href='{html.escape(_href(r['figure'], hrefs))}'>{html.escape(r['figure'])}</a>"
            if r["figure"]
            else ""
        )
        links = ", ".join(
            f"<a href='#{html.escape(e)}'>{html.escape(e)}</a>"
            for e in str(r["errata"]).split(", ")
            if e
        )
        number = html.escape(r["synthetic"])
        body.append(
            f"<tr><td><b>{html.escape(r['title'])}</b><br>{html.escape(r['where'])}</td>"
            f"<td>{html.escape(r['paper_says'])}</td>"
            f"<td class='{cls}'><b>{html.escape(r['verdict'])}</b></td>"
            f"<td><span class='num'>{number}</span><br><small>{html.escape(r['number'])}"
            f"</small></td><td class='num'>{html.escape(r['real'])}</td>"
            f"<td>{html.escape(r['condition'])}</td>"
            f"<td><small>{html.escape(r['threshold'])}<br>{html.escape(r['basis'])}</small></td>"
            f"<td>{fig}</td><td>{links}</td></tr>"
        )
    note = (
        "<p>One row per claim or formula of Li, Wu &amp; Fan (1990). The deciding number is the "
        "ratio of the paper's method's RMSE to the reference's (the corrected geometry, the "
        "normalised DLT, the gold-standard P, the optimal triangulation) with the interval of "
        "the two RMSEs' 95 % bootstrap intervals; the rule and its named threshold "
        "(<code>eyebench.study.verdicts</code>) are in <i>decided by</i>. Real data: the same "
        "ratio on the real-data tables, — where this run has none (the verdict then rests on "
        "synthetic data).</p>"
    )
    err_rows = "".join(
        f"<tr id='{html.escape(e['id'])}'><td><b>{html.escape(e['id'])}</b></td>"
        f"<td>{_code(e['where'])}</td><td>{_code(e['printed'])}</td>"
        f"<td>{_code(e['implemented'])}</td><td><small>{_code(e['test'])}</small>"
        "</td></tr>"
        for _, e in errata.iterrows()
    )
    errata_html = (
        "<h3>Errata of the paper (docs/paper-errata.md)</h3><table><tr><th>#</th><th>where</th>"
        f"<th>as printed</th><th>as implemented</th><th>test</th></tr>{err_rows}</table>"
        if len(errata)
        else "<p>Errata: docs/paper-errata.md.</p>"
    )
    return _page(
        "Verdicts: what a reader of the paper should believe",
        note + f"<table>{head}{''.join(body)}</table>" + errata_html,
    )


def ranking_html(table: pd.DataFrame, sentences: Mapping[str, str]) -> str:
    """The ranking page: per task its sentence, then its methods best first."""
    parts = [
        "<p>Per task, every method ranked by RMSE in every condition (each sweep point, metric "
        "and data set; 1 = best; exact results tie). <i>median rank</i> with a 95 % bootstrap "
        "interval over conditions; <i>near the best</i>: share of conditions where its RMSE is "
        "within 10 % of the best reliable method's (a method failing in more than 5 % of the "
        "trials of a condition is never near the best there); <i>failed</i>: mean failure "
        "rate, and where it fails most.</p>"
    ]
    for task in ranking.TASKS:
        t = table[table["task"] == task.key]
        if t.empty:
            continue
        rows = "".join(
            f"<tr><td>{html.escape(task.name(r['method']))}</td>"
            f"<td class='num'>{r['n_conditions']}</td>"
            f"<td class='num'>{fmt_rank(r['median_rank'], r['rank_lo'], r['rank_hi'])}</td>"
            f"<td class='num'>{fmt_percent(r['share_near_best'])}</td>"
            f"<td class='num'>{fmt_percent(r['failure_rate'])}</td>"
            f"<td class='num'>{fmt_percent(r['worst_failure'])}</td>"
            f"<td>{html.escape(r['worst_failure_at'])}</td></tr>"
            for _, r in t.iterrows()
        )
        parts.append(
            f"<h3>{html.escape(task.title)}</h3><p class='advice'>"
            f"{html.escape(sentences.get(task.key, ''))}</p><table><tr><th>method</th>"
            "<th>conditions</th><th>median rank</th><th>near the best</th><th>failed (mean)</th>"
            f"<th>failed (worst)</th><th>worst at</th></tr>{rows}</table>"
        )
    return _page("Which method to use", "".join(parts))


def _others(others: Mapping[str, str | os.PathLike] | None) -> dict[str, pd.DataFrame]:
    """The other tables (CSV, or parquet verified against its checksum); missing files are
    skipped, as a table without the columns a claim reads is by the claim."""
    from eyebench.study.tidy import verify_checksum

    def read(path) -> pd.DataFrame:
        if os.fspath(path).endswith(".parquet"):
            verify_checksum(path)
            return pd.read_parquet(path)
        return pd.read_csv(path, keep_default_na=False, na_values=[""])

    return {k: read(p) for k, p in (others or {}).items() if p and os.path.exists(p)}


def read_summaries(paths: Sequence[str | os.PathLike]) -> list[pd.DataFrame]:
    """The summary tables among ``paths`` (each verified against its checksum) that have the
    columns the verdicts and the ranking read (``metric``, ``rmse``); a study's table of
    another shape (the uncertainty study's) is skipped."""
    from eyebench.study.aggregate import read_summary
    from eyebench.study.tidy import verify_checksum

    out = []
    for path in paths:
        verify_checksum(path)
        head = pd.read_csv(path, nrows=0).columns
        if {"metric", "rmse", "method", "variant", "sweep", "x"} <= set(head):
            out.append(read_summary(path))
    return out


def write_verdicts(
    tables: Sequence[str | os.PathLike],
    headlines: Mapping[str, Mapping],
    csv: str | os.PathLike,
    html_path: str | os.PathLike,
    others: Mapping[str, str | os.PathLike] | None = None,
    errata: str | os.PathLike | None = None,
    hrefs: Mapping[str, str] | None = None,
    config: Mapping | None = None,
) -> pd.DataFrame:
    """Write the verdict table (CSV + provenance sidecar, HTML) from the summary tables.

    Parameters
    ----------
    tables : sequence of path-like
        Summary CSVs (each verified against its checksum file).
    headlines : mapping
        ``study -> {"sweep", "x"}``: each study's nominal condition.
    csv, html_path : path-like
        Destinations.
    others : mapping or None
        Name -> CSV path of the other tables a claim reads (``zero_cases``, real-data tables);
        missing files are skipped.
    errata : path-like or None
        ``docs/paper-errata.md`` (its table goes below the verdicts).
    hrefs : mapping or None
        Link addresses (module docstring).
    config : mapping or None
        Hashed into the provenance record.
    """
    summaries = read_summaries(tables)
    loaded = {k: pd.read_csv(p) for k, p in (others or {}).items() if p and os.path.exists(p)}
    table = verdicts.verdict_table(summaries, headlines, loaded)
    write_csv(table, csv)
    write_json(provenance(config, code=__name__), sidecar_path(csv))
    write_text(verdicts_html(table, read_errata(errata), hrefs), html_path)
    return table


def write_ranking(
    tables: Sequence[str | os.PathLike],
    csv: str | os.PathLike,
    html_path: str | os.PathLike,
    others: Mapping[str, str | os.PathLike] | None = None,
    base_seed: int = 0,
    config: Mapping | None = None,
) -> pd.DataFrame:
    """Write the method ranking (CSV + provenance sidecar, HTML with one sentence per task)."""
    summaries = read_summaries(tables)
    real = _others(others)
    table = ranking.ranking_table(summaries, real, base_seed)
    write_csv(table, csv)
    write_json(provenance(config, code=__name__), sidecar_path(csv))
    sentences = {
        t.key: advice_for(t, table, summaries, real).text
        for t in ranking.TASKS
        if t.key in set(table["task"])
    }
    write_text(ranking_html(table, sentences), html_path)
    return table


def advice_for(task, table: pd.DataFrame, summaries, real) -> Finding:
    """:func:`eyebench.study.ranking.advice` with the task's ranked conditions."""
    long = ranking.rank_conditions(ranking.conditions(task, summaries, real))
    return Finding(ranking.advice(task, table, long).text)


#: The condition of a verdict sentence whose sweep points would exceed the number budget.
PART_OF_THE_SWEEP = "on part of its sweep only (the points are in the verdict table)"


def verdict_findings(table: pd.DataFrame) -> list[Finding]:
    """One sentence per claim of a verdict table (at most three numbers each).

    A condition that names more sweep points than the sentence has numbers left (``except at
    origin depth = -100 mm, -10 mm, ...``) is replaced by :data:`PART_OF_THE_SWEEP`: the
    verdict table's ``condition`` column keeps the whole list.
    """
    out = []
    for _, r in table.iterrows():
        text = f"{r['title']}, {r['where']}: **{r['verdict']}**"
        if r["synthetic"] != verdicts.MISSING:
            text += f" ({r['number']}: {r['synthetic']})"
        if r["condition"]:
            full = f"{text}; it holds {r['condition']}"
            short = f"{text}; it holds {PART_OF_THE_SWEEP}"
            text = full if count_numbers(full) <= MAX_NUMBERS else short
        out.append(Finding(text + "."))
    return out


def advice_findings(
    table: pd.DataFrame, summaries: Sequence[pd.DataFrame], real=None
) -> list[Finding]:
    """The ranking's sentence of every task that ran."""
    return [
        advice_for(t, table, summaries, real or {})
        for t in ranking.TASKS
        if t.key in set(table["task"])
    ]


__all__ = [
    "advice_findings",
    "figure_items",
    "report_hrefs",
    "fmt_number",
    "read_errata",
    "verdict_findings",
    "write_ranking",
    "write_verdicts",
]
