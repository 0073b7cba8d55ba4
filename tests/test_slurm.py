"""The smoke study through Slurm: the same tables as a local run, byte for byte.

``workflow/cluster/local_slurm.sh`` installs Debian's slurm-wlm and munge, and starts a
single-node cluster on localhost (munged, slurmctld, slurmd); the smoke config
(configs/smoke.yaml) then runs with ``--executor slurm`` and the Slurm profile (profiles/slurm:
the chunks in groups of 10 per Slurm job, the small rules local) in a temporary copy of the
workflow, and every CSV table under ``results/`` must be byte-identical to those of the
session's local smoke run (``smoke_run`` in tests/conftest.py).
The daemons are stopped by the process ids the script recorded. Needs root and apt-get (or
the packages already installed); skips otherwise, with the reason.

It installs system packages and writes ``/etc/slurm`` and ``/etc/munge``, so ``make test``
runs it only where Slurm is already there (``sbatch`` on ``PATH``) or when asked:
``EYEBENCH_SLURM_TEST=1 make test`` (``.ci/run`` sets it). It takes about 3 minutes.
"""

from __future__ import annotations

import importlib.util
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import SMOKE_GROUP

from eyebench._workspace import copy_workflow

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "workflow" / "cluster" / "local_slurm.sh"
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
SMOKE = "configs/smoke.yaml"
# Bounds on every step (s); the whole test takes about 4 minutes on 2 cores.
INSTALL_TIMEOUT = 900
DAEMON_TIMEOUT = 120
RUN_TIMEOUT = 900

#: ``1``: run this test, starting a throw-away local cluster if no Slurm controller answers
#: (installs slurm-wlm and munge, writes /etc/slurm: root only); ``0``: skip it; unset: run it
#: against the running cluster only where ``sbatch`` is on PATH, never installing or writing.
OPT_IN = "EYEBENCH_SLURM_TEST"
ASKED = os.environ.get(OPT_IN, "")
NOT_ASKED = (
    f"{OPT_IN}=0"
    if ASKED == "0"
    else f"no sbatch on PATH; {OPT_IN}=1 runs it on a throw-away local cluster (installs "
    "slurm-wlm and munge, writes /etc/slurm)"
)

pytestmark = [
    pytest.mark.slurm,
    pytest.mark.xdist_group(SMOKE_GROUP),  # shares the session's smoke run
    pytest.mark.skipif(
        ASKED == "0" or (ASKED != "1" and shutil.which("sbatch") is None), reason=NOT_ASKED
    ),
]


def _controller_answers() -> bool:
    if shutil.which("scontrol") is None:
        return False
    ping = subprocess.run(["scontrol", "ping"], capture_output=True, text=True, timeout=30)
    return ping.returncode == 0 and "UP" in ping.stdout


def _skip_reason() -> str | None:
    """Why the throw-away cluster cannot be started here (None: it can)."""
    if ASKED != "1":
        return (
            "sbatch is on PATH but no Slurm controller answers; the test does not start one "
            f"unless {OPT_IN}=1 (installs slurm-wlm and munge, writes /etc/slurm)"
        )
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
    """A Slurm cluster to submit to: the running one, or a throw-away local one."""
    if importlib.util.find_spec("snakemake_executor_plugin_slurm") is None:
        pytest.fail(
            "snakemake-executor-plugin-slurm is not installed: it is pinned in "
            "constraints.txt, run `make venv`"
        )
    if _controller_answers():
        yield None  # nothing installed, started or written
        return
    reason = _skip_reason()
    if reason:
        pytest.skip(reason)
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
        ["squeue", "--me", "--states=all", "--noheader", "--format=%T"],
        capture_output=True,
        text=True,
        timeout=30,
        check=True,
    ).stdout
    return out.split().count("COMPLETED")


def test_smoke_study_on_slurm_matches_local_run(cluster, smoke_run, source_snapshot, tmp_path):
    """The session's local smoke run (tests/conftest.py) is the reference; both import the
    session's snapshot of the package (Slurm jobs inherit the environment)."""
    jobs_before = _completed_jobs()
    slurm = copy_workflow(tmp_path / "slurm")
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
    _run(slurm_cmd, slurm, RUN_TIMEOUT, source_snapshot)

    ours, theirs = _tables(smoke_run / "results"), _tables(slurm / "results")
    assert ours, "the local smoke run wrote no CSV table under results/"
    assert sorted(theirs) == sorted(ours)
    differ = [name for name in ours if ours[name] != theirs[name]]
    assert not differ, f"tables differ between the local and the Slurm run: {differ}"
    # the jobs really went through Slurm (finished jobs stay listed for MinJobAge = 300 s)
    assert _completed_jobs() > jobs_before
