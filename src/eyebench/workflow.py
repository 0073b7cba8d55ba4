"""The Snakemake glue: one function per rule, each taking the ``snakemake`` object of its job.

Every rule of ``workflow/rules`` has the same ``run:`` block, which builds the job's
``snakemake`` object (the one a ``script:`` directive would inject) and calls :func:`job`. That
runs the job in a child of the job server (:mod:`eyebench.jobserver`, a local run) or in a
Python process of its own (``python -m eyebench.workflow job``, e.g. on a cluster), never in
Snakemake's process. There :func:`run_here` sends the job's stderr (and logging) to the rule's
log file and calls the function named after the rule (:data:`ENTRIES`; the rules generated per
table study, ``table_<study>``, call :func:`table_study`). Each function reads the rule's
``input``, ``output`` and ``params`` by name, so every path comes from the rule, and imports
only what its job needs (a chunk job imports its study's modules, not matplotlib or the other
studies).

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

from eyebench import jobserver

__all__ = [
    "ENTRIES",
    "JobFailed",
    "entry",
    "job",
    "job_environment",
    "run_here",
    "run_in_own_process",
]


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
    reads = {key: smk.input[key] for key in entry.reads}
    entry.run_table(smk.params.section, dict(smk.output.items()), smk.config, reads)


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


class JobFailed(RuntimeError):
    """A job's process (a child of the job server, or a process of its own) failed."""


def job(smk: Any) -> None:
    """Run the job of ``smk``: what the ``run:`` block of every rule calls.

    The job runs in a child of the job server if one runs for this workflow on this host
    (:mod:`eyebench.jobserver`, started by the Snakefile for a local run), else in a Python
    process of its own (``python -m eyebench.workflow job``), never in the calling process:
    Snakemake calls a ``run:`` block in a thread of its own process, beside the other jobs'.

    Parameters
    ----------
    smk : snakemake.iocontainers.Snakemake
        The job's object (the one a ``script:`` directive would inject as ``snakemake``).

    Raises
    ------
    JobFailed
        The job failed or was ended by a signal (its traceback is in its log, ``smk.log[0]``).
    """
    env = job_environment(smk)
    code = jobserver.submit(smk, env)
    if code is None:
        code = run_in_own_process(smk, env)
    if code != 0:
        how = f"was ended by signal {-code}" if code < 0 else f"failed (exit status {code})"
        raise JobFailed(f"the job of rule {smk.rule} {how}; its log: {smk.log[0]}")


#: What Snakemake's ``shell`` (hence a ``script:`` directive) sets to a job's thread count: the
#: job server's list (:data:`eyebench.jobserver.THREAD_VARS`).
THREAD_VARIABLES = jobserver.THREAD_VARS
#: ... and to its ``tmpdir`` resource.
TMPDIR_VARIABLES = ("TMPDIR", "TMP", "TEMPDIR", "TEMP")


def job_environment(smk: Any, base: dict[str, str] | None = None) -> dict[str, str]:
    """The environment of a job: what Snakemake's ``shell`` gives the process of a script job.

    This process's environment (or ``base``) with the BLAS and OpenMP thread variables set to
    the job's ``threads`` (1 for every rule here: a job's numbers must not depend on how many
    threads its linear algebra splits into) and the temporary folder variables to its
    ``tmpdir`` resource, if it has one.
    """
    import os

    env = dict(os.environ if base is None else base)
    threads = str(int(getattr(smk, "threads", 1) or 1))
    env.update(dict.fromkeys(THREAD_VARIABLES, threads))
    resources = getattr(smk, "resources", None)
    tmpdir = resources.get("tmpdir", None) if hasattr(resources, "get") else None
    if tmpdir:
        env.update(dict.fromkeys(TMPDIR_VARIABLES, str(tmpdir)))
    return env


def run_in_own_process(smk: Any, env: dict[str, str] | None = None) -> int:
    """Run the job of ``smk`` in a new Python process (``python -m eyebench.workflow job``).

    The job's object goes through a private temporary file, with this process's ``sys.path``
    (the job imports what this process would). ``env``: the process's environment, default
    :func:`job_environment`. Returns the process's exit status (minus the signal number if a
    signal ended it).
    """
    import os
    import pickle
    import subprocess
    import tempfile

    fd, path = tempfile.mkstemp(prefix="eyebench-job-", suffix=".pickle")
    try:
        with os.fdopen(fd, "wb") as fh:
            payload = pickle.dumps(smk, protocol=pickle.HIGHEST_PROTOCOL)
            pickle.dump({"path": list(sys.path), "smk": payload}, fh)
        cmd = [sys.executable, "-m", "eyebench.workflow", "job", path]
        return subprocess.run(cmd, env=job_environment(smk) if env is None else env).returncode
    finally:
        try:
            os.unlink(path)
        except FileNotFoundError:  # removed by the job (it reads it first)
            pass


def _job_from_file(path: str) -> Any:
    """The job's object that :func:`run_in_own_process` wrote to ``path``; sets ``sys.path``."""
    import pickle

    with open(path, "rb") as fh:
        data = pickle.load(fh)
    sys.path[:] = data["path"] + [p for p in sys.path if p not in data["path"]]
    return pickle.loads(data["smk"])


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
    one = sub.add_parser("job", help="run one workflow job (what a rule's run block starts)")
    one.add_argument("file", help="the job's file, written by eyebench.workflow.job")
    args = parser.parse_args(argv)
    if args.command == "job":
        run_here(_job_from_file(args.file))
        return 0
    from eyebench.study.plan import repair

    for path, problem in repair(args.results):
        print(f"eyebench: {path}: {problem}; deleted, the next run rebuilds it", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
