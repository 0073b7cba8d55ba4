"""Reliability of the Snakemake pipeline: determinism, resumption, provenance.

Every run is in a temporary copy of the workflow (:mod:`eyebench._workspace`), never in the
user's results/. To stay within a few minutes on two cores the runs use the smoke config with
:data:`TINY` on top (the triangulation study only, 2 sweep points of sigma and one each of the
other sweeps, 2 chunks per point, 8 trials) and build only the triangulation tables. Bad
configs: ``tests/test_config_validation.py``.

Issue 7 asks for (section "Determinism and resumption"):

- byte-identical tables across two runs and across ``-c1`` and ``-c2``, and unchanged numbers
  for the existing sweep points when a sweep point is added;
- a run killed half way (SIGINT, SIGKILL) and started again completes with tables identical to
  an uninterrupted run; a truncated or corrupt intermediate file is detected and rebuilt, not
  aggregated;
- aggregation refuses to mix results of different configs or code versions.

Every intermediate parquet file has a checksum file (``<file>.sha256``): every read verifies it,
Snakemake lists a damaged file while it reads the workflow (changing nothing on disk), and the
one documented command ``python -m eyebench.workflow repair`` (which ``make report`` runs
before Snakemake) deletes it, so that the next run rebuilds it.
Tests of requirements the pipeline does not meet yet would be strict xfails naming what is
missing; there are none left.
"""

import io
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
import yaml
from snakemake.utils import update_config, validate

import eyebench
from eyebench._workspace import copy_package, copy_workflow, source_env
from eyebench.study import plan, tidy
from eyebench.study.aggregate import merge_chunks

pytestmark = [pytest.mark.pipeline, pytest.mark.xdist_group("pipeline")]

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
TINY = {
    "triangulation": {
        "trials": 8,
        "chunks": 2,
        # one sweep: the config's sweeps replace the default's, so the other two do not run
        "sweeps": {"sigma_px": [0.0, 0.5]},
    }
}
N_CHUNKS = 4  # 2 sweep points x 2 chunks
TARGETS = ["results/tables/triangulation.csv"]
TABLES = [
    "results/tidy/triangulation.parquet",
    "results/tidy/triangulation.csv",
    "results/tidy/triangulation.provenance.json",
    "results/tables/triangulation.csv",
    "results/tables/triangulation.parquet",
    "results/tables/triangulation.html",
]
RUN_TIMEOUT = 300


def make_workdir(path: Path, extra: dict | None = None) -> Path:
    """A copy of the workflow in ``path`` with configs/tiny.yaml (TINY, updated by ``extra``)."""
    copy_workflow(path)
    write_tiny(path, extra)
    return path


def write_tiny(work: Path, extra: dict | None = None) -> None:
    cfg = yaml.safe_load(yaml.safe_dump(TINY))
    for study, section in (extra or {}).items():
        cfg.setdefault(study, {}).update(section)
    (work / "configs" / "tiny.yaml").write_text(yaml.safe_dump(cfg))


def tiny_config() -> dict:
    """The config the TINY runs see: default + smoke + TINY merged, schema defaults set."""
    cfg = yaml.safe_load((ROOT / "configs" / "default.yaml").read_text())
    users = [yaml.safe_load((ROOT / "configs" / "smoke.yaml").read_text()), TINY]
    for user in users:
        update_config(cfg, yaml.safe_load(yaml.safe_dump(user)))
    # as the Snakefile does: the sweeps a config file lists replace the default's
    plan.replace_sweeps(cfg, users)
    validate(cfg, str(ROOT / "workflow" / "schemas" / "config.schema.yaml"))
    plan.replace_sweeps(cfg, users)
    return cfg


def snakemake_cmd(*args: str, cores: int = 2) -> list[str]:
    return [
        SNAKEMAKE,
        *TARGETS,
        "--configfile",
        "configs/smoke.yaml",
        "configs/tiny.yaml",
        "--cores",
        str(cores),
        "-q",
        *args,
    ]


def run(
    work: Path, *args: str, cores: int = 2, env: dict | None = None
) -> subprocess.CompletedProcess:
    return subprocess.run(
        snakemake_cmd(*args, cores=cores),
        cwd=work,
        capture_output=True,
        text=True,
        timeout=RUN_TIMEOUT,
        env=env,
    )


def repair(work: Path) -> subprocess.CompletedProcess:
    """``python -m eyebench.workflow repair`` in ``work``, as ``make report`` runs it."""
    return subprocess.run(
        [sys.executable, "-m", "eyebench.workflow", "repair"],
        cwd=work,
        capture_output=True,
        text=True,
        timeout=RUN_TIMEOUT,
    )


def run_ok(work: Path, *args: str, cores: int = 2, env: dict | None = None):
    res = run(work, *args, cores=cores, env=env)
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    return res


def table_bytes(work: Path) -> dict[str, bytes]:
    return {name: (work / name).read_bytes() for name in TABLES}


def assert_same_tables(work: Path, reference: dict[str, bytes]) -> None:
    differ = [name for name, data in table_bytes(work).items() if data != reference[name]]
    assert not differ, f"tables differ from the uninterrupted run: {differ}"


def chunk_files(work: Path) -> list[Path]:
    return sorted((work / "results" / "raw" / "triangulation").glob("*/*/chunk*.parquet"))


@pytest.fixture(scope="module")
def baseline(tmp_path_factory):
    """An uninterrupted run with -c2: its directory and the bytes of its tables."""
    work = make_workdir(tmp_path_factory.mktemp("baseline"))
    run_ok(work, cores=2)
    assert len(chunk_files(work)) == N_CHUNKS
    return work, table_bytes(work)


@pytest.fixture(scope="module")
def second_run(tmp_path_factory):
    """A second, independent run with -c1, every job in a process of its own (no job server)."""
    work = make_workdir(tmp_path_factory.mktemp("second"))
    run_ok(work, cores=1, env={**os.environ, "EYEBENCH_JOBSERVER": "off"})
    return work


# ---- determinism -------------------------------------------------------------------------------


def test_two_runs_with_one_and_two_cores_give_byte_identical_tables(baseline, second_run):
    """Two independent runs, -c2 and -c1, write byte-identical tidy and summary tables.

    The -c2 run forks its jobs from the job server (eyebench.jobserver), the -c1 run starts a
    process per job: the server changes no byte of a table.
    """
    assert_same_tables(second_run, baseline[1])


def test_a_local_run_forks_its_jobs_from_the_job_server_unless_told_not_to(baseline, second_run):
    """Every job log of the -c2 run says it was forked from the server; none of the -c1 run."""
    forked = "job forked from the job server"
    for work, want in ((baseline[0], True), (second_run, False)):
        logs = sorted((work / "logs").rglob("*.log"))
        assert len(logs) >= N_CHUNKS + 2, logs  # the chunks, the merge and the summary
        for log in logs:
            assert (forked in log.read_text()) is want, (log, want)
    for a, b in zip(chunk_files(baseline[0]), chunk_files(second_run), strict=True):
        assert a.relative_to(baseline[0]) == b.relative_to(second_run)
        assert a.read_bytes() == b.read_bytes(), f"chunk {a.name} differs"


def test_an_added_sweep_point_changes_no_existing_number(baseline, tmp_path):
    work = make_workdir(tmp_path / "added")
    sweeps = {**TINY["triangulation"]["sweeps"], "sigma_px": [0.0, 0.25, 0.5]}
    write_tiny(work, {"triangulation": {"sweeps": sweeps}})
    run_ok(work)
    for name, key in [
        (
            "results/tidy/triangulation.parquet",
            ["sweep", "x", "method", "variant", "metric", "trial"],
        ),
        ("results/tables/triangulation.parquet", ["sweep", "x", "method", "variant", "metric"]),
    ]:
        old = pd.read_parquet(baseline[0] / name)
        new = pd.read_parquet(work / name)
        assert ((new["sweep"] == "sigma_px") & (new["x"] == 0.25)).any(), "the new point is missing"
        kept = new.merge(old[key], on=key, how="inner")[new.columns]
        kept = kept.sort_values(key, kind="stable").reset_index(drop=True)
        old = old.sort_values(key, kind="stable").reset_index(drop=True)
        pd.testing.assert_frame_equal(kept, old, check_exact=True)


def test_a_method_subset_keeps_the_numbers_of_the_methods_it_runs(baseline, tmp_path):
    """``triangulation.methods`` runs only those; their rows and summaries are unchanged."""
    keep = ["paper", "crlb"]
    work = make_workdir(tmp_path / "subset", {"triangulation": {"methods": keep}})
    run_ok(work)
    for name, key in [
        (TABLES[0], ["sweep", "x", "method", "variant", "metric", "trial"]),
        (TABLES[4], ["sweep", "x", "method", "variant", "metric"]),
    ]:
        new = pd.read_parquet(work / name)
        old = pd.read_parquet(baseline[0] / name)
        # the "scene" rows describe the trial's scene (covered radius), not a method: always kept
        assert set(new["method"]) == {*keep, "scene"}
        old = old[old["method"].isin([*keep, "scene"])]
        old = old.sort_values(key, kind="stable").reset_index(drop=True)
        new = new.sort_values(key, kind="stable").reset_index(drop=True)
        pd.testing.assert_frame_equal(new, old, check_exact=True)


def test_failures_are_counted_rows_not_dropped_rows(baseline):
    """Every (sweep point, method, metric) has all its trials; the summary counts the failed."""
    work = baseline[0]
    df = pd.read_parquet(work / TABLES[0])
    trials = TINY["triangulation"]["trials"]
    groups = df.groupby(["sweep", "x", "method", "variant", "metric"])
    assert (groups.size() == trials).all()
    assert groups["trial"].apply(lambda t: sorted(t) == list(range(trials))).all()
    assert (
        df.loc[df["failed"], "value"].isna().all() and df.loc[~df["failed"], "value"].notna().all()
    )
    summary = pd.read_parquet(work / TABLES[4])
    assert (summary["n"] == trials).all()
    n_failed = groups["failed"].sum().rename("expected").reset_index()
    merged = summary.merge(n_failed, on=["sweep", "x", "method", "variant", "metric"])
    assert (merged["n_failed"] == merged["expected"]).all()
    assert (merged["failure_rate"] == merged["n_failed"] / trials).all()
    ok = summary["failure_rate"] < 1.0
    assert summary.loc[ok, "rmse"].notna().all(), "a NaN statistic beside successful trials"


# ---- resumption ----------------------------------------------------------------------------------


def _interrupt(work: Path, sig: int, after: int = 1) -> int:
    """Start a run, send ``sig`` to its process group once ``after`` chunks exist."""
    proc = subprocess.Popen(
        snakemake_cmd(cores=2),
        cwd=work,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,  # its own process group, like a terminal's foreground job
        # pytest-xdist workers ignore SIGINT, and an ignored signal stays ignored across exec:
        # give the run the default disposition a user's shell would
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    deadline = time.monotonic() + RUN_TIMEOUT
    try:
        while len(chunk_files(work)) < after:
            if proc.poll() is not None or time.monotonic() > deadline:
                pytest.fail("the run ended or stalled before it could be interrupted")
            time.sleep(0.05)
        os.killpg(proc.pid, sig)
        proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    return len(chunk_files(work))


def test_a_run_killed_half_way_resumes_to_identical_tables(baseline, tmp_path):
    """Ctrl-C (SIGINT to the process group) half way, then the plain command again.

    (SIGKILL, which leaves the lock and outputs not marked complete, is
    :func:`test_a_plain_restart_needs_no_flags`.)
    """
    # the chunks take about a second each: on a quiet machine a run can outpace the signal, so
    # up to three fresh attempts, and the test fails unless one of them was really interrupted
    for attempt in range(3):
        work = make_workdir(tmp_path / f"killed{attempt}")
        done = _interrupt(work, signal.SIGINT)
        if done < N_CHUNKS:
            break
    assert done < N_CHUNKS, "the run finished before the signal; nothing was interrupted"
    assert not (work / TABLES[0]).exists()
    for path in chunk_files(work):  # what was written is whole: atomic writes
        pq.read_table(path)
    run_ok(work)
    assert_same_tables(work, baseline[1])


# Loaded by every Python process of a run whose PYTHONPATH holds its folder: a job in a process
# of its own (``python -m eyebench.workflow job``, the first one only) does not exit after it has
# written its outputs: it leaves a marker file and waits, so Snakemake has not yet marked those
# outputs complete.
HANG_AFTER_OUTPUTS = """
import atexit, os, sys, time

def _hang():
    own_job = sys.argv[0].replace(os.sep, "/").endswith("eyebench/workflow.py")
    if not (own_job and sys.argv[1:2] == ["job"]):
        return
    try:
        fd = os.open(os.path.join(os.environ["EYEBENCH_TEST_HANG"], "hanging"),
                     os.O_CREAT | os.O_EXCL | os.O_WRONLY)
    except FileExistsError:
        return
    os.close(fd)
    time.sleep(120)  # killed long before; a bound in case the test is

atexit.register(_hang)
"""


def test_a_plain_restart_needs_no_flags(baseline, tmp_path):
    """A run killed (SIGKILL) while a job's outputs exist but are not yet marked complete is
    finished by the plain command, with the documented ``--unlock`` first and no other flag.

    That state makes Snakemake stop with IncompleteFilesException unless rerun-incomplete is
    set; the workflow profile sets it (every file is written atomically, so redoing the job is
    safe). The state is made deterministically: a job is held just after writing its outputs.
    """
    work = make_workdir(tmp_path / "restart")
    hook = tmp_path / "hook"
    hook.mkdir()
    (hook / "sitecustomize.py").write_text(HANG_AFTER_OUTPUTS)
    # every job in a process of its own, as on a cluster: the hook holds the first one
    env = {
        **os.environ,
        "PYTHONPATH": str(hook),
        "EYEBENCH_TEST_HANG": str(hook),
        "EYEBENCH_JOBSERVER": "off",
    }
    proc = subprocess.Popen(
        snakemake_cmd(cores=2),
        cwd=work,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    try:
        deadline = time.monotonic() + RUN_TIMEOUT
        while not (hook / "hanging").exists():
            if proc.poll() is not None or time.monotonic() > deadline:
                pytest.fail("no job reached the end of its script")
            time.sleep(0.05)
        time.sleep(0.5)  # the marker is written after the outputs; let the sleep begin
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert len(chunk_files(work)) < N_CHUNKS and not (work / TABLES[0]).exists()
    assert run(work, "--unlock").returncode == 0
    # without the workflow profile, the same restart stops at the incomplete outputs
    refused = run(work, "-n", "--workflow-profile", "none")
    out = refused.stdout + refused.stderr
    assert refused.returncode != 0 and "IncompleteFilesException" in out, out[-2000:]
    run_ok(work)  # the plain command: the profile in the workflow copy is found by itself
    assert_same_tables(work, baseline[1])


def silently_corrupted(data: bytes) -> bytes:
    """``data`` (a parquet file) with one value changed by one unit in the last place: a whole,
    readable file of the same schema and provenance, whose numbers differ. Only the checksum
    file can tell (parquet's optional page checksums are neither written nor verified by
    pyarrow by default), as with a flipped bit in a data page that a reader decodes silently.
    """
    table = pq.read_table(io.BytesIO(data))
    values = table.column("value").to_numpy(zero_copy_only=False).copy()
    i = int(np.flatnonzero(np.isfinite(values))[0])
    values[i] = np.nextafter(values[i], np.inf)
    damaged = table.set_column(
        table.schema.get_field_index("value"), "value", pa.array(values, pa.float64())
    ).replace_schema_metadata(table.schema.metadata)
    out = io.BytesIO()
    pq.write_table(damaged, out)
    # what a reader sees: the same rows and provenance, one value different
    ref, got = pd.read_parquet(io.BytesIO(data)), pd.read_parquet(io.BytesIO(out.getvalue()))
    assert got.drop(columns="value").equals(ref.drop(columns="value"))
    same = (got["value"] == ref["value"]) | (got["value"].isna() & ref["value"].isna())
    assert (~same).sum() == 1
    assert pq.read_schema(io.BytesIO(out.getvalue())).metadata == table.schema.metadata
    return out.getvalue()


def _clone(baseline, dst: Path) -> Path:
    """A copy of the finished baseline run (results and Snakemake's metadata)."""
    shutil.copytree(baseline[0], dst, symlinks=True)
    return dst


@pytest.mark.parametrize(
    "damage",
    ["truncated", "corrupted", "no-checksum", "truncated-tidy-table", "truncated-summary-table"],
)
def test_a_damaged_chunk_is_detected_and_rebuilt(baseline, tmp_path, damage):
    """A damaged chunk (or tidy or summary table): a run refuses it, naming it and the repair
    command; after ``python -m eyebench.workflow repair`` a run rebuilds it."""
    work = _clone(baseline, tmp_path / "damaged")
    victim = {"truncated-tidy-table": work / TABLES[0], "truncated-summary-table": work / TABLES[3]}
    victim = victim.get(damage, chunk_files(work)[1])
    data = victim.read_bytes()
    if damage.startswith("truncated"):
        victim.write_bytes(data[: len(data) // 2])
    elif damage == "corrupted":  # the worst case: a whole file that reads, with other numbers
        victim.write_bytes(silently_corrupted(data))
    else:  # killed between the chunk and its checksum file
        tidy.checksum_path(victim).unlink()
    res = run(work)
    name = str(victim.relative_to(work))
    assert f"WARNING {name}: " in res.stderr and "eyebench.workflow repair" in res.stderr
    if res.returncode != 0:  # a reader refused it, naming it and the command that repairs it
        logs = "".join(p.read_text() for p in (work / "logs").rglob("*.log"))
        assert f"{name}: " in logs and "eyebench.workflow repair" in logs
    still = tidy.checksum_problem(victim) not in (None, "missing")
    assert still or damage == "no-checksum"  # a missing checksum file is a missing output
    fixed = repair(work)
    assert fixed.returncode == 0, fixed.stderr[-3000:]
    assert (f"{name}: " in fixed.stderr) == still, fixed.stderr[-3000:]
    run_ok(work)
    assert victim.read_bytes() == data, "the damaged file was not rebuilt"
    assert tidy.checksum_problem(victim) is None
    assert_same_tables(work, baseline[1])


# ---- code version --------------------------------------------------------------------------------


def _edited_source(work: Path, old: str, new: str) -> dict:
    """An environment whose eyebench is a copy of src/eyebench with one edit of paper/fixed.py.

    The venv's eyebench is an editable install (a path entry in a .pth file), so PYTHONPATH
    puts the copy first, for the Snakemake process and for the jobs it starts.
    """
    src = work / "edited_src"
    package = copy_package(src)  # the source this test process (and the baseline run) imports
    fixed = package / "paper" / "fixed.py"
    text = fixed.read_text()
    assert old in text
    fixed.write_text(text.replace(old, new, 1))
    return source_env(src)


def test_a_code_edit_rebuilds_the_chunks_that_run_it(baseline, tmp_path):
    """An edit of code the triangulation chunks import (not of the workflow) rebuilds them all.

    Snakemake's own code trigger sees only the rules and scripts, which are unchanged; the
    hash of the eyebench code is a parameter of every rule, so its params trigger reruns them,
    and a dry run shows it. The edit changes no number, so the rebuilt tables hold the
    baseline's numbers.
    """
    work = _clone(baseline, tmp_path / "code-edit")
    before = {p: p.stat().st_mtime_ns for p in chunk_files(work)}
    env = _edited_source(work, "COPLANAR_TOL = 1e-9", "COPLANAR_TOL = 1e-9\n_EDITED = True")
    dry = subprocess.run(
        [*snakemake_cmd("-n"), "--quiet", "rules"],
        cwd=work,
        capture_output=True,
        text=True,
        timeout=RUN_TIMEOUT,
        env=env,
    )
    assert dry.returncode == 0, dry.stderr[-3000:]
    assert f"mc_chunk {N_CHUNKS}" in " ".join((dry.stdout + dry.stderr).split()), dry.stdout
    run_ok(work, env=env)
    after = {p: p.stat().st_mtime_ns for p in chunk_files(work)}
    assert all(after[p] != before[p] for p in before), "a chunk of the old code was kept"
    want = plan_code_sha256(env)
    for path in [*chunk_files(work), work / TABLES[0]]:
        assert tidy.read_provenance(path)["code_sha256"] == want, path.name
    assert want != tidy.read_provenance(chunk_files(baseline[0])[0])["code_sha256"]
    # the same numbers; the tidy files differ from the baseline's only in their provenance's
    # code hash; the summary's code (eyebench.study.aggregate) does not run paper/fixed.py, so
    # its record is the baseline's
    for name in TABLES:
        new, old = work / name, baseline[0] / name
        differ = set() if name.startswith("results/tables/") else {"code_sha256"}
        if name.endswith(".parquet"):
            pd.testing.assert_frame_equal(pd.read_parquet(new), pd.read_parquet(old))
            a, b = tidy.read_provenance(new), tidy.read_provenance(old)
            assert {k for k in a if a[k] != b[k]} == differ, name
        elif name.endswith(".json"):
            a, b = json.loads(new.read_text()), json.loads(old.read_text())
            assert {k for k in a if a[k] != b[k]} == {"code_sha256"}, name
        else:
            assert new.read_bytes() == baseline[1][name], name


def plan_code_sha256(env: dict) -> str:
    """The chunk code hash of the triangulation study as the edited source gives it."""
    out = subprocess.run(
        [
            sys.executable,
            "-c",
            "from eyebench.study import plan; print(plan.chunk_code_sha256('triangulation'))",
        ],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    return out.stdout.strip()


def test_a_docstring_edit_rebuilds_nothing(baseline, tmp_path):
    work = _clone(baseline, tmp_path / "doc-edit")
    before = {p: p.stat().st_mtime_ns for p in chunk_files(work)}
    env = _edited_source(
        work, '"""Calibrate a fixed camera', '"""Calibrate (reworded) a fixed camera'
    )
    run_ok(work, env=env)
    assert {p: p.stat().st_mtime_ns for p in chunk_files(work)} == before
    assert_same_tables(work, baseline[1])


def test_a_chunk_of_other_code_is_refused_not_merged(baseline, tmp_path):
    """A whole chunk whose provenance names other code (copied in from another run, its
    Snakemake metadata unchanged) stops the merge, naming it. No mixed table is written: the
    tidy table is gone (Snakemake removes a job's outputs when it reruns it) and the summary
    tables downstream are left as they were.
    """
    work = _clone(baseline, tmp_path / "stale")
    victim = chunk_files(work)[1]  # merged after chunk_files(work)[0], whose record is current
    prov = tidy.read_provenance(victim)
    prov["code_sha256"] = "0" * 64
    tidy.write_parquet(pd.read_parquet(victim), victim, prov)
    tidy.write_checksum(victim)
    res = run(work)
    assert res.returncode != 0, "a chunk of other code was merged"
    log = (work / "logs" / "merge" / "triangulation.log").read_text()
    assert f"{victim.relative_to(work)}: provenance differs from" in log
    assert "code_sha256 ('" in log and f"' vs '{'0' * 64}')" in log
    assert "results of different configs or code versions cannot be mixed" in log
    assert not (work / TABLES[0]).exists()
    for name in TABLES[3:]:
        assert (work / name).read_bytes() == baseline[1][name], name


def test_a_dry_run_or_lint_changes_nothing_on_disk(baseline, tmp_path):
    """A damaged chunk is listed by -n, --lint and --report, not touched; a real run rebuilds it."""
    work = _clone(baseline, tmp_path / "dry")
    victim = chunk_files(work)[2]
    data = victim.read_bytes()
    victim.write_bytes(data[: len(data) // 2])
    side = tidy.checksum_path(victim).read_bytes()
    before = sorted(p.relative_to(work) for p in work.rglob("*") if ".snakemake" not in p.parts)
    for args in (["-n"], ["--lint"], ["--report", "report.html"]):
        res = run(work, *args)
        assert f"{victim.relative_to(work)}: checksum mismatch" in res.stderr, res.stderr[-3000:]
        assert "eyebench.workflow repair" in res.stderr
        assert victim.read_bytes() == data[: len(data) // 2], f"{args} changed the chunk"
        assert tidy.checksum_path(victim).read_bytes() == side, f"{args} changed its checksum"
    (work / "report.html").unlink(missing_ok=True)  # the one file --report is asked to write
    after = sorted(p.relative_to(work) for p in work.rglob("*") if ".snakemake" not in p.parts)
    assert after == before, "a command that runs no job created or deleted files"
    assert repair(work).returncode == 0
    run_ok(work)
    assert victim.read_bytes() == data
    assert_same_tables(work, baseline[1])


def test_aggregation_refuses_chunks_of_other_code(baseline, tmp_path):
    """Chunks that agree with each other but not with the code that merges them."""
    paths = _copy_chunks(baseline, tmp_path, 2)
    for path in paths:
        prov = tidy.read_provenance(path)
        prov["code_sha256"] = "0" * 64
        tidy.write_parquet(pd.read_parquet(path), path, prov)
        tidy.write_checksum(path)
    merge_chunks(paths, tmp_path / "t.parquet", tmp_path / "t.csv")  # no config: no check
    with pytest.raises(ValueError, match="code_sha256.*computed by other code"):
        merge_chunks(paths, tmp_path / "u.parquet", tmp_path / "u.csv", config=tiny_config())
    assert not (tmp_path / "u.parquet").exists()


# ---- provenance ----------------------------------------------------------------------------------


def test_every_table_carries_its_provenance(baseline):
    """Chunks and tidy table: the hash of the study's config scope; summary: with bootstrap."""
    work = baseline[0]
    records = []
    for path in [*chunk_files(work), work / TABLES[0], work / TABLES[4]]:
        prov = tidy.read_provenance(path)
        assert prov is not None, f"{path.name}: no provenance in the parquet metadata"
        records.append(prov)
    sidecar = tidy.sidecar_path(work / TABLES[0])
    assert json.loads(sidecar.read_text()) == records[-2]
    for prov in records:
        assert len(prov["config_sha256"]) == 64
        assert prov["eyebench_version"] == eyebench.__version__
        assert len(prov["code_sha256"]) == 64 and prov["code_modules"]
        assert prov["dependencies"]["numpy"] and prov["dependencies"]["opencv-python-headless"]
    cfg = tiny_config()
    data_hash = tidy.config_hash(tidy.config_scope(cfg, "triangulation"))
    assert {p["config_sha256"] for p in records[:-1]} == {data_hash}, "one run, several configs"
    assert records[-1]["config_sha256"] == tidy.config_hash(
        tidy.config_scope(cfg, "triangulation", bootstrap=True)
    )
    assert records[-1]["config_keys"] == ["base_seed", "bootstrap", "triangulation"]


def test_editing_another_study_keeps_the_chunks_mergeable(baseline, tmp_path):
    """Snakemake does not rerun the chunks of an unedited study; they merge with a rebuilt one.

    After an edit of the dlt section, one triangulation chunk is rebuilt (here: it is damaged)
    and the others are kept: their provenance must still agree, so it may not hash the whole
    config.
    """
    work = _clone(baseline, tmp_path / "edited")
    lost, *kept = chunk_files(work)
    lost.write_bytes(lost.read_bytes()[:100])
    before = {p: p.stat().st_mtime_ns for p in kept}
    write_tiny(work, {"dlt": {"trials": 7}})
    assert repair(work).returncode == 0
    run_ok(work)
    assert {p: p.stat().st_mtime_ns for p in kept} == before, "unedited chunks were rerun"
    assert_same_tables(work, baseline[1])


def _copy_chunks(baseline, tmp_path: Path, n: int | None = None) -> list[Path]:
    """Copies of the baseline's chunk files (with their checksum files)."""
    paths = []
    for i, src in enumerate(chunk_files(baseline[0])[:n]):
        dst = tmp_path / f"chunk{i}.parquet"
        shutil.copy2(src, dst)
        shutil.copy2(tidy.checksum_path(src), tidy.checksum_path(dst))
        paths.append(dst)
    return paths


def _mixed_chunks(baseline, tmp_path: Path, field: str) -> list[Path]:
    """The baseline's chunk files, one of them rewritten with a different provenance."""
    paths = _copy_chunks(baseline, tmp_path)
    victim = paths[3]
    prov = tidy.read_provenance(victim)
    if field == "config":
        prov["config_sha256"] = tidy.config_hash({"another": "config"})
    elif field == "eyebench_version":
        prov["eyebench_version"] = "0.0.0-other"
    elif field == "code":
        prov["code_sha256"] = "0" * 64
    elif field == "dependencies":
        prov["dependencies"]["numpy"] = "1.0.0"
    else:
        prov = None
    tidy.write_parquet(pd.read_parquet(victim), victim, prov)
    tidy.write_checksum(victim)  # a whole file: only its provenance is different
    return paths


def test_merging_chunks_of_one_provenance_works(baseline, tmp_path):
    paths = _copy_chunks(baseline, tmp_path, 2)
    df = merge_chunks(paths, tmp_path / "t.parquet", tmp_path / "t.csv")
    assert len(df) == sum(len(pd.read_parquet(p)) for p in paths)
    assert tidy.read_provenance(tmp_path / "t.parquet") == tidy.read_provenance(paths[0])


@pytest.mark.parametrize(
    ("field", "named"),
    [
        ("config", "config_sha256"),
        ("eyebench_version", "eyebench_version"),
        ("code", "code_sha256"),
        ("dependencies", "dependencies.numpy"),
        ("missing", "no provenance record"),
    ],
)
def test_aggregation_refuses_to_mix_provenance(baseline, tmp_path, field, named):
    paths = _mixed_chunks(baseline, tmp_path, field)
    with pytest.raises(ValueError, match="provenance") as err:
        merge_chunks(paths, tmp_path / "t.parquet", tmp_path / "t.csv")
    assert "chunk3.parquet" in str(err.value) and named in str(err.value)
    assert not (tmp_path / "t.parquet").exists()


def test_aggregation_refuses_chunks_of_another_config(baseline, tmp_path):
    """Chunks that agree with each other but not with the config given to the merge."""
    paths = _copy_chunks(baseline, tmp_path, 2)
    cfg = tiny_config()
    merge_chunks(paths, tmp_path / "t.parquet", tmp_path / "t.csv", config=cfg)
    cfg["triangulation"]["n_points"] += 1
    with pytest.raises(ValueError, match="config_sha256.*another config"):
        merge_chunks(paths, tmp_path / "u.parquet", tmp_path / "u.csv", config=cfg)
