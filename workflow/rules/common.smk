# Config validation, damaged-file repair, sweep targets and per-job seeds. The logic lives in
# eyebench.study.plan (tested); these are the named helpers the rules call.
import sys
from pathlib import Path

import yaml
from snakemake.exceptions import WorkflowError
from snakemake.utils import validate

from eyebench.study import plan

SCHEMA = Path(workflow.basedir) / "workflow" / "schemas" / "config.schema.yaml"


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


def discard_damaged_files():
    """Delete truncated or corrupt chunk, tidy and summary files (checksum mismatch or no
    checksum file) so that they are rebuilt.

    Runs in the main Snakemake process only (not in the per-job processes of a cluster
    executor), and not while another Snakemake holds this directory's lock: a running job may
    be between writing a file and its checksum. A command that runs no job (-n, --lint,
    --report, ...) only lists the damaged files: it must change nothing on disk.
    """
    if not workflow.is_main_process:
        return
    if not plan.executes_jobs(sys.argv):
        for path, problem in plan.damaged_intermediates(config):
            print(
                f"eyebench: WARNING {path}: {problem}; a run (not this command) will delete "
                "and rebuild it",
                file=sys.stderr,
            )
        return
    locks = Path(".snakemake/locks")
    if locks.is_dir() and any(locks.iterdir()):
        print(
            "eyebench: another Snakemake holds the lock (or a killed one left it: run "
            "snakemake --unlock); not checking the intermediate files",
            file=sys.stderr,
        )
        return
    for path, problem in plan.discard_damaged_intermediates(config):
        print(
            f"eyebench: WARNING {path}: {problem}; deleted, it will be rebuilt",
            file=sys.stderr,
        )


def code_version(module):
    """Hash of the eyebench code a rule's script runs, for its params (see plan.code_version)."""
    return plan.code_version(module)


def chunk_code(wildcards):
    """Hash of the code a chunk of this study runs: the study module and the job runner."""
    return plan.chunk_code_sha256(wildcards.study)


validate_config()
discard_damaged_files()


wildcard_constraints:
    study="|".join(plan.MC_STUDIES),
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
    """Their checksum files: discard_damaged_files rewrites the one of a deleted chunk, which
    makes the merge rerun and so rebuild the chunk (a missing input alone would not)."""
    return [f"{path}.sha256" for path in chunk_files(wildcards)]


def study_tables():
    """The per-study summary tables, in report order."""
    return [f"results/tables/{name}.csv" for name in plan.MC_STUDIES]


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
    return {name: config[name]["headline"] for name in plan.MC_STUDIES}


def study_sweeps(wildcards):
    """The sweeps of one study, one figure each."""
    return list(config[wildcards.study]["sweeps"])
