"""Shared test set-up: the Hypothesis profiles, the Slurm opt-in and the pipeline workspaces.

Hypothesis. Locally the default profile draws new examples on every run (and remembers the
failing ones in ``.hypothesis/``). With ``CI`` set (the CI runner sets ``CI=true``) the ``ci``
profile is loaded: derandomised (the examples depend only on the test and the pinned versions,
so a CI run cannot fail by chance, and a failure reproduces on every run), no example database,
no deadline and no timing health check (both depend on the machine's load). Every failure found
so far is an explicit ``@example`` of its test, so it is tested under both profiles.
``HYPOTHESIS_PROFILE=ci`` selects the CI profile anywhere.

Slurm. ``tests/test_slurm.py`` runs only where ``sbatch`` is on ``PATH`` (against the cluster
whose controller answers; it installs and writes nothing) or when ``EYEBENCH_SLURM_TEST=1``
asks (``.ci/run`` does): then, as root, it may install Slurm and start a throw-away cluster.
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

from eyebench._workspace import copy_package, copy_workflow, snakemake_executable, source_env

settings.register_profile(
    "ci",
    derandomize=True,
    database=None,
    deadline=None,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.load_profile(
    os.environ.get("HYPOTHESIS_PROFILE") or ("ci" if os.environ.get("CI") else "default")
)


# ---- the smoke pipeline run ------------------------------------------------------------------

#: The xdist group of every test that reads :func:`smoke_run` (``--dist loadgroup`` runs a group
#: on one worker, so the session's one smoke run serves them all).
SMOKE_GROUP = "smoke"


@pytest.fixture(scope="session")
def source_snapshot(tmp_path_factory) -> dict[str, str]:
    """An environment whose ``eyebench`` is a copy of the package taken once per session.

    The pipeline runs that are compared with each other import it (Snakemake and every job it
    starts), so that an edit of ``src/`` while the tests run cannot make them differ, nor make
    a merge refuse chunks computed by the code before the edit.
    """
    dest = tmp_path_factory.mktemp("source")
    copy_package(dest)
    return source_env(dest)


@pytest.fixture(scope="session")
def smoke_run(tmp_path_factory, source_snapshot) -> Path:
    """The whole smoke study (``configs/smoke.yaml``: every study, sweep and rule of the default
    DAG, tiny), run once per session in a workspace copy; its folder (``results/`` inside).

    Tests read it; a test that edits it or reruns jobs in it works on a copy.
    """
    work = copy_workflow(tmp_path_factory.mktemp("smoke"))
    cmd = [snakemake_executable(), "--configfile", "configs/smoke.yaml", "--cores", "2", "-q"]
    run = subprocess.run(
        cmd, cwd=work, env=source_snapshot, capture_output=True, text=True, timeout=900
    )
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    return work
