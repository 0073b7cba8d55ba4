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
    if "code_hash" in spec:  # what computing a code hash costs in the child: files parsed
        from eyebench import _code

        before = _code._source_digest.cache_info()
        digest = _code.code_sha256(spec["code_hash"])
        after = _code._source_digest.cache_info()
        with open(spec["out"], "w", encoding="utf-8") as fh:
            json.dump({"hash": digest, "parsed": after.misses - before.misses}, fh)
    if "print" in spec:
        print(spec["print"])
        print(spec["print"], file=sys.stderr)
    if "sleep" in spec:
        time.sleep(spec["sleep"])
    if "raise" in spec:
        raise RuntimeError(spec["raise"])
    if "exit" in spec:
        raise SystemExit(spec["exit"])
