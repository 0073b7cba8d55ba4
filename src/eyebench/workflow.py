"""The Snakemake glue: one function per rule, each taking the ``snakemake`` object of its job.

Every rule of ``workflow/rules`` runs ``workflow/scripts/run.py``, which calls :func:`run`; it
sends the job's stderr (and logging) to the rule's log file and calls the function named after
the rule (:data:`ENTRIES`; the rules generated per table study, ``table_<study>``, call
:func:`table_study`). Each function reads the rule's ``input``, ``output`` and ``params`` by
name, so every path comes from the rule, and imports only what its job needs (a chunk job
imports its study's modules, not matplotlib or the other studies).

``python -m eyebench.workflow repair [results]`` deletes the damaged intermediate files
(:func:`eyebench.study.plan.repair`) so that the next run rebuilds them; ``make report`` runs it
before Snakemake.
"""

from __future__ import annotations

import logging
import sys
import traceback
from collections.abc import Callable
from typing import Any

__all__ = ["ENTRIES", "entry", "run", "run_here"]


def run_chunk(smk: Any) -> None:
    """``mc_chunk``: one Monte-Carlo chunk (:func:`eyebench.study.runner.run_job_to_file`)."""
    from eyebench.study.runner import run_job_to_file

    w = smk.wildcards
    run_job_to_file(
        study=w.study,
        sweep=w.sweep,
        x=float(w.x),
        chunk=int(w.chunk),
        n_trials=smk.params.n_trials,
        seed=smk.params.seed,
        section=smk.params.section,
        config=smk.config,
        out=smk.output.parquet,
    )


def merge(smk: Any) -> None:
    """``merge``: a study's chunks into its tidy table."""
    from eyebench.study.aggregate import merge_chunks

    merge_chunks(list(smk.input.chunks), smk.output.parquet, smk.output.csv, config=smk.config)


def study_table(smk: Any) -> None:
    """``study_table``: a study's summary table (CSV, parquet, HTML)."""
    from eyebench.study.aggregate import study_tables

    o = smk.output
    study_tables(smk.input.tidy, o.csv, o.parquet, o.html, config=smk.config)


def headline(smk: Any) -> None:
    """``headline``: every method at each study's representative condition."""
    from eyebench.study.aggregate import headline as write_headline

    write_headline(list(smk.input.tables), smk.output.csv, smk.output.html, config=smk.config)


def table_study(smk: Any) -> None:
    """``table_<study>``: the one job of a table study writes its outputs."""
    from eyebench.study.registry import study

    entry = study(smk.params.study)
    entry.run_table(smk.params.section, dict(smk.output.items()), smk.config)


def figures(smk: Any) -> None:
    """``sweep_figures``: a study's figures from its summary table, one per sweep."""
    from eyebench.study.registry import study

    study(smk.wildcards.study).draw_figures(smk.input.table, smk.params.sweeps, smk.output[0])


def printed_vs_corrected(smk: Any) -> None:
    """``printed_vs_corrected``: the printed formula against the corrected ray."""
    from eyebench.study.figures import printed_vs_corrected as draw

    draw(smk.input.table, smk.output[0])


def psi_map_figure(smk: Any) -> None:
    """``psi_map_figure``: the psi = 0 error over the image."""
    from eyebench.study.figures import psi_map_figure as draw

    draw(smk.input.map, smk.output[0])


def scene_figure(smk: Any) -> None:
    """``scene_figure``: the 3D view of the scenes."""
    from eyebench.study.figures import scene_figure as draw

    draw(smk.output[0], seed=smk.params.seed)


def handeye_budget(smk: Any) -> None:
    """``handeye_budget``: the hand-eye error budget (table, page, figure)."""
    from eyebench.study.budget import budget_tables

    o = smk.output
    budget_tables(smk.input.tidy, o.csv, o.html, o.png)


def findings(smk: Any) -> None:
    """``findings``: the findings page from the summary and study tables."""
    from eyebench.study.findings import write_findings

    summaries = dict(zip(smk.params.studies, smk.input.tables, strict=True))
    tables = dict(zip(smk.params.table_names, smk.input.study_tables, strict=True))
    write_findings(
        summaries,
        tables,
        smk.output.rst,
        smk.output.html,
        config=smk.config,
        glance=(smk.input.verdicts, smk.input.ranking),
    )


def verdicts(smk: Any) -> None:
    """``verdicts``: a verdict for each claim of the paper (:mod:`eyebench.study.glance`)."""
    from eyebench.study.glance import report_hrefs, write_verdicts

    write_verdicts(
        list(smk.input.tables),
        smk.params.headline,
        smk.output.csv,
        smk.output.html,
        others=dict(zip(smk.params.table_names, smk.input.others, strict=True)),
        errata=smk.input.errata[0] if smk.input.errata else None,
        hrefs=report_hrefs(smk.params.figures, smk.report_href),
        config=smk.config,
    )


def ranking(smk: Any) -> None:
    """``ranking``: which method to use per task (:mod:`eyebench.study.glance`)."""
    from eyebench.study.glance import write_ranking

    write_ranking(
        list(smk.input.tables),
        smk.output.csv,
        smk.output.html,
        others=dict(zip(smk.params.table_names, smk.input.others, strict=True)),
        base_seed=smk.params.base_seed,
        config=smk.config,
    )


#: Rule name -> the function its job runs.
ENTRIES: dict[str, Callable[[Any], None]] = {
    "mc_chunk": run_chunk,
    "merge": merge,
    "study_table": study_table,
    "headline": headline,
    "sweep_figures": figures,
    "printed_vs_corrected": printed_vs_corrected,
    "psi_map_figure": psi_map_figure,
    "scene_figure": scene_figure,
    "handeye_budget": handeye_budget,
    "findings": findings,
    "verdicts": verdicts,
    "ranking": ranking,
}
TABLE_RULE_PREFIX = "table_"


def entry(rule: str) -> Callable[[Any], None]:
    """The function of a rule (ValueError naming the known rules)."""
    if rule in ENTRIES:
        return ENTRIES[rule]
    if rule.startswith(TABLE_RULE_PREFIX):
        return table_study
    raise ValueError(
        f"rule: expected one of {sorted(ENTRIES)} or {TABLE_RULE_PREFIX}<study>, got {rule!r}"
    )


def run(smk: Any) -> None:
    """Run the job of ``smk``: in a child of the job server if one runs, else in this process.

    The job server (:mod:`eyebench.jobserver`, started by the Snakefile for a local run) has the
    modules already imported; without one, :func:`run_here` runs the job here. Exits with the
    child's status, or by its signal, when the server ran it and it failed.
    """
    from eyebench import jobserver

    code = jobserver.submit(smk)
    if code is None:
        run_here(smk)
    elif code != 0:
        jobserver.exit_with(code)


def run_here(smk: Any) -> None:
    """Run the job of ``smk.rule`` in this process; its stderr and logging go to ``smk.log[0]``."""
    fn = entry(smk.rule)
    with open(smk.log[0], "w", encoding="utf-8") as log:
        sys.stderr = log
        logging.basicConfig(
            level=logging.INFO,
            format="%(asctime)s %(name)s %(message)s",
            stream=log,
            force=True,
        )
        from eyebench import jobserver

        if jobserver.SERVER_PID is not None:
            logging.getLogger("eyebench.workflow").info(
                "job forked from the job server %d (its imports done once)", jobserver.SERVER_PID
            )
        try:
            fn(smk)
        except BaseException:
            traceback.print_exc(file=log)  # the log names the failure; Snakemake shows it too
            raise
        finally:
            logging.shutdown()
            sys.stderr = sys.__stderr__


def main(argv: list[str] | None = None) -> int:
    """``python -m eyebench.workflow repair [results]``."""
    import argparse

    parser = argparse.ArgumentParser(prog="python -m eyebench.workflow")
    sub = parser.add_subparsers(dest="command", required=True)
    rep = sub.add_parser("repair", help="delete damaged intermediate files so a run rebuilds them")
    rep.add_argument("results", nargs="?", default="results", help="results folder")
    args = parser.parse_args(argv)
    from eyebench.study.plan import repair

    for path, problem in repair(args.results):
        print(f"eyebench: {path}: {problem}; deleted, the next run rebuilds it", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
