# Config validation, damaged-file warnings, sweep targets and per-job seeds. The logic lives in
# eyebench.study.plan and eyebench.study.registry (tested); these are the named helpers the
# rules call. Reading this file changes nothing on disk.
import sys
from pathlib import Path

import yaml
from snakemake.exceptions import WorkflowError
from snakemake.iocontainers import Snakemake
from snakemake.utils import validate

from eyebench.study import plan, registry
from eyebench.workflow import job

SCHEMA = Path(workflow.basedir) / "workflow" / "schemas" / "config.schema.yaml"


def run_job(input, output, params, wildcards, threads, resources, log, rule):
    """The run block of every rule: its job, in a child of the job server or a process of its own.

    eyebench.workflow.job gets the job's `snakemake` object, the one a script directive would
    inject, and never runs the job in this (Snakemake's) process.
    """
    job_files = (input, output, params, wildcards, threads, resources, log)
    job(Snakemake(*job_files, config, rule, None))


def user_configs():
    """The contents of the --configfile files, in command-line order."""
    out = []
    for path in workflow.overwrite_configfiles or ():
        with open(path, encoding="utf-8") as fh:
            out.append(yaml.safe_load(fh) or {})
    return out


def validate_config():
    """Reject a bad config before any job: the JSON schema, then what it cannot express.

    The sweeps a --configfile lists for a study replace the default ones (Snakemake's merge
    alone would keep a sweep deleted from a copy of configs/default.yaml), before and after
    the schema fills in its defaults.
    """
    users = user_configs()
    notes = plan.replace_sweeps(config, users)
    try:
        validate(config, str(SCHEMA))
    except WorkflowError as err:
        # jsonschema names an unexpected key but not the keys that would have been accepted
        hints = plan.unknown_keys(config, yaml.safe_load(SCHEMA.read_text()))
        if not hints:
            raise
        raise WorkflowError(str(err) + "\n" + "\n".join(hints)) from None
    plan.replace_sweeps(config, users)
    if workflow.is_main_process:
        for note in notes:
            print(f"eyebench: {note}", file=sys.stderr)
    try:
        plan.check_config(config)
    except ValueError as err:
        raise WorkflowError(str(err)) from None


def list_damaged_files():
    """Name the truncated or corrupt intermediate files (checksum mismatch or no checksum file).

    Only reads (main process only): `python -m eyebench.workflow repair`, which `make report`
    runs first, deletes them so that the run rebuilds them; a reader refuses a damaged file.
    """
    if not workflow.is_main_process:
        return
    for path, problem in plan.damaged_intermediates(config):
        print(
            f"eyebench: WARNING {path}: {problem}; `python -m eyebench.workflow repair` (make "
            "report runs it) deletes it, and the next run rebuilds it",
            file=sys.stderr,
        )


def code_version(module):
    """Hash of the eyebench code a rule's job runs, for its params (see plan.code_version)."""
    return plan.code_version(module)


def chunk_code(wildcards):
    """Hash of the code a chunk of this study runs: the study module and the job runner."""
    return plan.chunk_code_sha256(wildcards.study)


validate_config()
list_damaged_files()

MC_STUDIES = plan.MC_STUDIES
FIGURE_STUDIES = [s.name for s in registry.monte_carlo_studies() if s.figures]
TABLE_STUDIES = registry.table_studies()


wildcard_constraints:
    study="|".join(MC_STUDIES),
    sweep="[a-z0-9_]+",
    x="[-+0-9.e]+|inf",
    chunk="[0-9]+",


def all_targets():
    """Every file of the study: tidy tables, summary tables, figures, findings."""
    return plan.final_targets(config)


def chunk_files(wildcards):
    """The chunk files of one study, merged into its tidy table."""
    return [job.path for job in plan.jobs(config, wildcards.study)]


def chunk_checksums(wildcards):
    """Their checksum files, which the merge verifies the chunks against."""
    return [f"{path}.sha256" for path in chunk_files(wildcards)]


def study_tables():
    """The per-study summary tables, in report order."""
    return [registry.study(name).table_path for name in MC_STUDIES]


def headline_tables():
    """The summary tables of the studies in the headline table."""
    return [s.table_path for s in registry.monte_carlo_studies() if s.in_headline]


def job_of(wildcards):
    """The job (trial range and seed) a chunk rule runs."""
    return plan.find_job(
        config, wildcards.study, wildcards.sweep, wildcards.x, wildcards.chunk
    )


def job_seed(wildcards):
    """The job's seed: a hash of (base_seed, study, sweep, x, chunk)."""
    return job_of(wildcards).seed


def job_n_trials(wildcards):
    """Trials in this chunk (the last chunk may be shorter)."""
    return job_of(wildcards).n_trials


def study_section(wildcards):
    """The study's config section, passed whole to its run_chunk."""
    return config[wildcards.study]


def headline_conditions():
    """The representative condition of each study, for the headline table."""
    return {name: config[name]["headline"] for name in MC_STUDIES}


def errata_doc():
    """docs/paper-errata.md, whose table the verdict page carries ([] in a copy without docs)."""
    path = Path(workflow.basedir) / "docs" / "paper-errata.md"
    return [str(path)] if path.exists() else []


def verdict_figures():
    """The report items of the figures the verdict table links to (those this run draws)."""
    from eyebench.study.glance import figure_items

    return figure_items(all_targets())


def sweep_figure_labels(wildcards, input):
    """Labels of a study's figure against one sweep (study, swept parameter, metric), read at
    report time from the summary table it is drawn from."""
    from eyebench.study.report_labels import sweep_figure_labels as labels

    return labels(wildcards.study, wildcards.sweep, input[0])


def fixed_figure_labels(name):
    """Labels of a figure that is not a sweep figure (eyebench.study.report_labels.FIXED)."""
    from eyebench.study.report_labels import FIXED

    return FIXED[name]


def glance_table_names():
    """The registered tables the verdicts and the ranking read besides the summaries (the
    zero-case map, the real-data tables), those this workflow has."""
    from eyebench.study.glance import OTHER_TABLES

    paths = registry.table_paths()
    return [name for name in OTHER_TABLES if name in paths]


def glance_table_paths():
    """Their paths, in the same order."""
    paths = registry.table_paths()
    return [paths[name] for name in glance_table_names()]


def study_sweeps(wildcards):
    """The sweeps of one study, one figure each."""
    return list(config[wildcards.study]["sweeps"])


def findings_table_names():
    """The names of the tables the findings read besides the summaries."""
    return list(plan.findings_tables(config))


def findings_table_paths():
    """Their paths, in the same order."""
    return list(plan.findings_tables(config).values())


def table_outputs(study):
    """The files the job of a table study writes, its HTML page and figures marked for the
    report."""
    out = {}
    for key, path in study.outputs.items():
        if path.endswith(".html"):
            path = report(
                path,
                caption=f"../../report/{study.name}.rst",
                category="4 Tables",
                subcategory=study.name,
                labels={"study": study.name, "type": "table"},
            )
        elif path.endswith(".png"):
            path = report(
                path,
                caption=f"../../report/{study.name}_figure.rst",
                category="3 Figures",
                subcategory=study.name,
                labels={"study": study.name, "type": "figure"},
            )
        out[key] = path
    return out


def table_inputs(study):
    """The files the job of a table study reads (its data sets), checked before any job."""
    try:
        return study.input_files(config)
    except ValueError as err:
        raise WorkflowError(str(err)) from None


def table_reads(study):
    """The other table studies' files the job of a table study reads, with their checksum
    files, by name (its run_table gets them as reads)."""
    return study.read_files()
