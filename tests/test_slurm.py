"""The smoke study through Slurm: the same tables as a local run, byte for byte.

``workflow/cluster/local_slurm.sh`` installs Debian's slurm-wlm and munge, and starts a
single-node cluster on localhost (munged, slurmctld, slurmd); the smoke config
(configs/smoke.yaml) then runs once locally and then once with ``--executor slurm`` and the
Slurm profile (profiles/slurm: the chunks in groups of 10 per Slurm job, the small rules local),
each in its own temporary copy of the workflow, and every CSV table under ``results/`` must be
byte-identical. The local reference omits the rules that write no CSV (figures, findings).
The daemons are stopped by the process ids the script recorded. Needs root and apt-get (or
the packages already installed); skips otherwise, with the reason.
"""

from __future__ import annotations

import importlib.util
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from eyebench.bench import copy_workflow

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "workflow" / "cluster" / "local_slurm.sh"
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
SMOKE = "configs/smoke.yaml"
# Bounds on every step (s); the whole test takes about 4 minutes on 2 cores.
INSTALL_TIMEOUT = 900
DAEMON_TIMEOUT = 120
RUN_TIMEOUT = 900

# the rules whose outputs include no CSV table (omitted from the local reference run)
NO_TABLES = [
    "sweep_figures",
    "printed_vs_corrected",
    "psi_map_figure",
    "scene_figure",
    "handeye_method_figures",
    "handeye_findings",
    "findings",
]

pytestmark = [pytest.mark.slurm, pytest.mark.xdist_group("slurm")]


def _skip_reason() -> str | None:
    if os.geteuid() != 0:
        return "needs root: installs slurm-wlm and munge with apt-get and starts Slurm daemons"
    have_slurm = all(shutil.which(exe) for exe in ("slurmctld", "slurmd", "munged", "sbatch"))
    if not have_slurm and shutil.which("apt-get") is None:
        return "apt-get is unavailable and Slurm is not installed"
    return None


def _run(cmd: list, cwd: Path, timeout: float, env: dict | None = None):
    proc = subprocess.run(
        [str(c) for c in cmd], cwd=cwd, capture_output=True, text=True, timeout=timeout, env=env
    )
    if proc.returncode != 0:
        tail = "\n".join((proc.stdout + proc.stderr).splitlines()[-40:])
        pytest.fail(f"{' '.join(map(str, cmd))} failed ({proc.returncode}):\n{tail}")
    return proc


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    reason = _skip_reason()
    if reason:
        pytest.skip(reason)
    if importlib.util.find_spec("snakemake_executor_plugin_slurm") is None:
        pytest.fail(
            "snakemake-executor-plugin-slurm is not installed: it is pinned in "
            "constraints.txt, run `make venv`"
        )
    _run(["bash", SCRIPT, "install"], ROOT, INSTALL_TIMEOUT)
    state = tmp_path_factory.mktemp("slurm-state")
    try:
        _run(["bash", SCRIPT, "start", state], ROOT, DAEMON_TIMEOUT)
        yield state
    finally:
        subprocess.run(["bash", str(SCRIPT), "stop", str(state)], timeout=DAEMON_TIMEOUT)


def _tables(results: Path) -> dict[str, bytes]:
    return {str(p.relative_to(results)): p.read_bytes() for p in sorted(results.rglob("*.csv"))}


def _completed_jobs() -> int:
    out = subprocess.run(
        ["squeue", "--states=all", "--noheader", "--format=%T"],
        capture_output=True,
        text=True,
        timeout=30,
        check=True,
    ).stdout
    return out.split().count("COMPLETED")


def test_smoke_study_on_slurm_matches_local_run(cluster, tmp_path):
    jobs_before = _completed_jobs()
    local, slurm = tmp_path / "local", tmp_path / "slurm"
    for work in (local, slurm):
        work.mkdir()
        copy_workflow(ROOT, work)
    # both runs import one snapshot of the package (Slurm jobs inherit the environment), so
    # that an edit of src/ during the test cannot make them differ
    shutil.copytree(
        ROOT / "src" / "eyebench",
        tmp_path / "src" / "eyebench",
        ignore=shutil.ignore_patterns("__pycache__"),
    )
    env = {**os.environ, "PYTHONPATH": str(tmp_path / "src")}
    cores = str(len(os.sched_getaffinity(0)))
    # The reference first, then the cluster run: one after the other, since both would compete
    # for the same cores. The reference omits the rules that write no CSV table (figures and
    # findings: nothing of theirs is compared); the Slurm run runs the whole smoke study.
    local_cmd = [SNAKEMAKE, "--configfile", SMOKE, "--cores", cores, "--quiet"]
    _run([*local_cmd, "--omit-from", *NO_TABLES], local, RUN_TIMEOUT, env)
    slurm_cmd = [
        SNAKEMAKE,
        "--configfile",
        SMOKE,
        "--profile",
        slurm / "profiles" / "slurm",
        "--executor",
        "slurm",
        # the profile's 10 s suits a real queue; this cluster starts a job within a second
        "--slurm-init-seconds-before-status-checks",
        "1",
        "--quiet",
    ]
    _run(slurm_cmd, slurm, RUN_TIMEOUT, env)

    ours, theirs = _tables(local / "results"), _tables(slurm / "results")
    assert ours, "the local smoke run wrote no CSV table under results/"
    assert sorted(theirs) == sorted(ours)
    differ = [name for name in ours if ours[name] != theirs[name]]
    assert not differ, f"tables differ between the local and the Slurm run: {differ}"
    # the jobs really went through Slurm (finished jobs stay listed for MinJobAge = 300 s)
    assert _completed_jobs() > jobs_before
