"""Shared test set-up: the Hypothesis profiles, the Slurm opt-in and the pipeline workspaces.

Hypothesis. Locally the default profile draws new examples on every run (and remembers the
failing ones in ``.hypothesis/``). With ``CI`` set (the CI runner sets ``CI=true``) the ``ci``
profile is loaded: derandomised (the examples depend only on the test and the pinned versions,
so a CI run cannot fail by chance, and a failure reproduces on every run), no example database,
no deadline and no timing health check (both depend on the machine's load). Every failure found
so far is an explicit ``@example`` of its test, so it is tested under both profiles.
``HYPOTHESIS_PROFILE=ci`` selects the CI profile anywhere.

Slurm. ``tests/test_slurm.py`` runs a local Slurm cluster (and may install it); it runs only
when ``sbatch`` is on ``PATH`` or ``EYEBENCH_SLURM_TEST=1`` asks for it (``.ci/run`` does).
"""

from __future__ import annotations

import os

from hypothesis import HealthCheck, settings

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
