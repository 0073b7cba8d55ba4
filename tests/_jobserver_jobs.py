"""Jobs for the job server's tests (tests/test_jobserver.py): the server imports this module.

A "job" here is a dict standing for a job's ``snakemake`` object; :func:`job` does what it says.
"""

import json
import os
import sys
import time


def job(spec: dict) -> None:
    """Write what the child sees to ``spec["out"]``, then print, sleep, fail or exit as asked."""
    with open(spec["out"], "w", encoding="utf-8") as fh:
        json.dump(
            {
                "pid": os.getpid(),
                "cwd": os.getcwd(),
                "env": os.environ.get("EYEBENCH_TEST_VALUE"),
                "path_has": spec.get("path_entry") in sys.path,
            },
            fh,
        )
    if "print" in spec:
        print(spec["print"])
        print(spec["print"], file=sys.stderr)
    if "sleep" in spec:
        time.sleep(spec["sleep"])
    if "raise" in spec:
        raise RuntimeError(spec["raise"])
    if "exit" in spec:
        raise SystemExit(spec["exit"])
