"""The workflow glue (eyebench.workflow): one entry per rule, called with a snakemake object.

The rules' script (workflow/scripts/run.py) only calls :func:`eyebench.workflow.run`; these tests
call it in process with the objects Snakemake would pass (``snakemake.io.Namedlist``), so the
glue is tested without a Snakemake run.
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


def test_every_rule_has_an_entry_and_runs_the_one_script():
    assert set(RULES) == set(workflow.ENTRIES)
    for s in registry.table_studies():
        assert workflow.entry(f"table_{s.name}") is workflow.table_study
    with pytest.raises(ValueError, match="rule: expected one of"):
        workflow.entry("bogus")
    for path in RULE_FILES:
        scripts = re.findall(r"^\s+script:\s*\n\s+(\S+)", path.read_text(), re.M)
        assert set(scripts) <= {"SCRIPT"}, path.name
    assert sorted(p.name for p in (ROOT / "workflow" / "scripts").iterdir()) == ["run.py"]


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
    workflow.run(smk)
    out = Path(smk.output.parquet)
    df = pd.read_parquet(out)
    assert checksum_problem(out) is None
    assert set(df["chunk"]) == {1} and sorted(set(df["trial"])) == [3, 4, 5]
    assert read_provenance(out)["code_sha256"] == plan.chunk_code_sha256("triangulation")
    log = Path(smk.log[0]).read_text()
    assert "triangulation/sigma_px/0.5/chunk1: 3 trials" in log


def test_a_failing_job_puts_its_traceback_in_the_log(tmp_path):
    config = copy.deepcopy(CONFIG)
    smk = _chunk_job(tmp_path, config)
    smk.wildcards = Namedlist(fromdict={**dict(smk.wildcards.items()), "sweep": "focal_mm"})
    with pytest.raises(ValueError, match="sweep: expected one of"):
        workflow.run(smk)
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
    workflow.run(smk)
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
    workflow.run(smk)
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
