"""The workflow glue (eyebench.workflow): one entry per rule, called with a snakemake object.

Every rule's run block only calls ``run_job`` (workflow/rules/common.smk), which hands the job to
:func:`eyebench.workflow.job`; these tests call the glue with the objects Snakemake would pass
(``snakemake.io.Namedlist``), in process (:func:`eyebench.workflow.run_here`) or, as a run block
does without a job server, in a process of its own, so the glue is tested without a Snakemake
run.
"""

import copy
import re
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
import yaml
from snakemake.iocontainers import Namedlist

from eyebench import workflow
from eyebench.study import plan, registry
from eyebench.study.seeds import job_seed
from eyebench.study.tidy import checksum_problem, read_provenance

ROOT = Path(__file__).resolve().parents[1]
CONFIG = yaml.safe_load((ROOT / "configs" / "default.yaml").read_text())
RULE_FILES = sorted((ROOT / "workflow" / "rules").glob("*.smk"))
RULES = re.findall(r"^rule (\w+):", "".join(p.read_text() for p in RULE_FILES), re.M)


def job(rule, tmp_path, output=None, inputs=None, params=None, wildcards=None, config=CONFIG):
    return SimpleNamespace(
        rule=rule,
        input=Namedlist(fromdict=inputs or {}),
        output=Namedlist(fromdict={k: str(tmp_path / v) for k, v in (output or {}).items()}),
        params=Namedlist(fromdict=params or {}),
        wildcards=Namedlist(fromdict=wildcards or {}),
        log=Namedlist([str(tmp_path / "job.log")]),
        config=config,
    )


RUN_BLOCK = "run_job(input, output, params, wildcards, threads, resources, log, rule)"


def test_every_rule_has_an_entry_and_the_one_run_block():
    assert set(RULES) == set(workflow.ENTRIES)
    for s in registry.table_studies():
        assert workflow.entry(f"table_{s.name}") is workflow.table_study
    with pytest.raises(ValueError, match="rule: expected one of"):
        workflow.entry("bogus")
    n_rules = 0
    for path in RULE_FILES:
        text = path.read_text()
        assert not re.search(r"^\s+(script|shell|notebook|wrapper):", text, re.M), path.name
        # a rule's last directive is its run block, whose one line is the call
        blocks = re.findall(r"^(\s+)run:\s*\n((?:\1\s+.*\n?)+)", text, re.M)
        assert all(body.strip() == RUN_BLOCK for _, body in blocks), path.name
        n_rules += len(re.findall(r"^\s*rule\b", text, re.M))
        assert len(blocks) == len(re.findall(r"^\s*rule\b", text, re.M)) - ("rule all" in text), (
            path.name
        )
    assert n_rules >= len(RULES)
    assert not (ROOT / "workflow" / "scripts").exists()


def _chunk_job(tmp_path, config):
    section = config["triangulation"]
    seed = job_seed(config["base_seed"], "triangulation", "sigma_px", 0.5, 1)
    return job(
        "mc_chunk",
        tmp_path,
        output={"parquet": "chunk1.parquet", "sha256": "chunk1.parquet.sha256"},
        params={"section": section, "seed": seed, "n_trials": 3, "code": ""},
        wildcards={"study": "triangulation", "sweep": "sigma_px", "x": "0.5", "chunk": "1"},
        config=config,
    )


def test_a_chunk_job_writes_its_chunk_and_logs_to_the_rule_log(tmp_path):
    config = copy.deepcopy(CONFIG)
    config["triangulation"].update(trials=6, chunks=2)
    smk = _chunk_job(tmp_path, config)
    workflow.run_here(smk)
    out = Path(smk.output.parquet)
    df = pd.read_parquet(out)
    assert checksum_problem(out) is None
    assert set(df["chunk"]) == {1} and sorted(set(df["trial"])) == [3, 4, 5]
    assert read_provenance(out)["code_sha256"] == plan.chunk_code_sha256("triangulation")
    log = Path(smk.log[0]).read_text()
    assert "triangulation/sigma_px/0.5/chunk1: 3 trials" in log


def test_without_a_server_a_run_block_runs_the_job_in_a_process_of_its_own(tmp_path, monkeypatch):
    """:func:`eyebench.workflow.job` with no job server: ``python -m eyebench.workflow job``.

    The job must not run in the calling process (Snakemake's, where a run block is a thread
    beside the other jobs'): this process's ``run_here`` is made to fail, and the job still
    writes its chunk and log. Its temporary file is removed.
    """
    import tempfile

    monkeypatch.delenv("EYEBENCH_JOBSERVER", raising=False)

    def not_here(smk):
        raise AssertionError("the job ran in the calling process")

    monkeypatch.setattr(workflow, "run_here", not_here)
    private_tmp = tmp_path / "tmp"  # not the shared /tmp, where other runs' jobs come and go
    private_tmp.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(private_tmp))
    config = copy.deepcopy(CONFIG)
    config["triangulation"].update(trials=6, chunks=2)
    smk = _chunk_job(tmp_path, config)
    workflow.job(smk)
    out = Path(smk.output.parquet)
    assert checksum_problem(out) is None
    assert sorted(set(pd.read_parquet(out)["trial"])) == [3, 4, 5]
    assert "triangulation/sigma_px/0.5/chunk1: 3 trials" in Path(smk.log[0]).read_text()
    assert list(private_tmp.iterdir()) == []  # its job file is removed


def test_a_job_runs_with_its_thread_count_and_tmpdir_as_snakemakes_shell_would_set(
    tmp_path, monkeypatch
):
    """The job's environment, for the server's child and for a process of its own alike.

    A script job got it from Snakemake's shell: the BLAS/OpenMP thread variables set to the
    rule's threads (1). Without them a job started from a multi-threaded environment splits its
    linear algebra differently and changes the last bits of a table (seen on Slurm).
    """
    import subprocess
    from types import SimpleNamespace

    from eyebench import jobserver

    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "8")
    monkeypatch.setenv("EYEBENCH_TEST_VALUE", "kept")
    seen = {}

    def submit(smk, env):
        seen["server"] = env
        return None  # no server: the job goes to a process of its own

    def run(cmd, env):
        seen["own"] = env
        return SimpleNamespace(returncode=0)

    monkeypatch.setattr(jobserver, "submit", submit)
    monkeypatch.setattr(subprocess, "run", run)
    smk = _chunk_job(tmp_path, copy.deepcopy(CONFIG))
    smk.threads = 1
    smk.resources = Namedlist(fromdict={"tmpdir": str(tmp_path)})
    workflow.job(smk)
    assert set(seen) == {"server", "own"}
    for env in seen.values():
        assert {env[name] for name in workflow.THREAD_VARIABLES} == {"1"}
        assert {env[name] for name in workflow.TMPDIR_VARIABLES} == {str(tmp_path)}
        assert env["EYEBENCH_TEST_VALUE"] == "kept"


def test_a_run_block_raises_naming_the_rule_and_log_when_its_job_fails(tmp_path, monkeypatch):
    monkeypatch.delenv("EYEBENCH_JOBSERVER", raising=False)
    smk = _chunk_job(tmp_path, copy.deepcopy(CONFIG))
    smk.wildcards = Namedlist(fromdict={**dict(smk.wildcards.items()), "sweep": "focal_mm"})
    with pytest.raises(workflow.JobFailed, match=r"rule mc_chunk failed \(exit status 1\)") as err:
        workflow.job(smk)
    assert smk.log[0] in str(err.value)
    log = Path(smk.log[0]).read_text()
    assert "Traceback" in log and "sweep: expected one of" in log
    assert not Path(smk.output.parquet).exists()


def test_a_failing_job_puts_its_traceback_in_the_log(tmp_path):
    config = copy.deepcopy(CONFIG)
    smk = _chunk_job(tmp_path, config)
    smk.wildcards = Namedlist(fromdict={**dict(smk.wildcards.items()), "sweep": "focal_mm"})
    with pytest.raises(ValueError, match="sweep: expected one of"):
        workflow.run_here(smk)
    log = Path(smk.log[0]).read_text()
    assert "Traceback" in log and "sweep: expected one of" in log
    assert not Path(smk.output.parquet).exists()


def test_a_table_study_job_writes_every_output_it_declares(tmp_path):
    study = registry.study("psi_map")
    outputs = {k: Path(v).name for k, v in study.outputs.items()}
    section = {"grid_u": 5, "grid_v": 4, "psi_deg": [5.0]}
    smk = job(
        "table_psi_map",
        tmp_path,
        output=outputs,
        params={"study": "psi_map", "section": section, "code": ""},
    )
    workflow.run_here(smk)
    for name in outputs.values():
        assert (tmp_path / name).exists(), name
    assert checksum_problem(tmp_path / outputs["parquet"]) is None
    assert len(pd.read_parquet(tmp_path / outputs["parquet"])) == 5 * 4


def test_the_findings_job_reads_the_paths_its_rule_passes(tmp_path):
    from eyebench.study.aggregate import summarize_tidy
    from eyebench.study.runner import run_job
    from eyebench.study.tidy import write_checksum, write_csv

    section = CONFIG["triangulation"]
    df = run_job("triangulation", "sigma_px", 0.5, 0, 3, np.random.default_rng(1), section)
    table = tmp_path / "somewhere" / "tri.csv"  # any path: the rule's, not a rebuilt one
    table.parent.mkdir()
    write_csv(summarize_tidy(df, 20, 0.95, 1), table)
    write_checksum(table)
    from eyebench.study.glance import write_ranking, write_verdicts

    heads = {"triangulation": CONFIG["triangulation"]["headline"]}
    v, r = tmp_path / "v.csv", tmp_path / "r.csv"
    write_verdicts([table], heads, v, tmp_path / "v.html")
    write_ranking([table], r, tmp_path / "r.html")
    smk = job(
        "findings",
        tmp_path,
        inputs={
            "tables": [str(table)],
            "checksums": [f"{table}.sha256"],
            "study_tables": [],
            "verdicts": str(v),
            "ranking": str(r),
        },
        output={"rst": "f.rst", "html": "f.html"},
        params={"studies": ["triangulation"], "table_names": []},
    )
    workflow.run_here(smk)
    text = (tmp_path / "f.rst").read_text()
    assert "At the nominal condition (pixel noise sigma = 0.5 px) the paper's least" in text
    assert "At a glance" in text and "Two-image triangulation (eq. 3-2): use" in text
    assert "<html" in (tmp_path / "f.html").read_text()


def test_a_chunk_job_imports_neither_pandas_nor_matplotlib():
    """Start-up: a chunk job imports its study's code, not the table and figure libraries."""
    import subprocess
    import sys

    modules = [s.module for s in registry.monte_carlo_studies()]
    code = (
        "import sys, eyebench.workflow, eyebench.study.runner, "
        + ", ".join(modules)
        + "; heavy = [m for m in ('pandas', 'matplotlib', 'snakemake') if m in sys.modules]"
        + "; print(heavy); raise SystemExit(bool(heavy))"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stdout + res.stderr
