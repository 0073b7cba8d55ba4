"""With the legacy cameras (configs/legacy.yaml) every study gives the numbers it gave before
the camera presets.

``tests/expected/legacy_rows.parquet`` holds chunk 0 of one job per sweep point of the smoke
config of that time for every Monte-Carlo study, computed by ``tests/expected/legacy_rows.py``
from main's code before the presets existed (commit 0e72d54, after the hand-eye refinement,
its consistency checks and the new triangulators; first captured at f41c902). The same jobs
(same seeds) rerun
here on configs/default.yaml with configs/legacy.yaml merged over it. The new
``covered_radius`` rows and the hand-eye budget's ``lens`` source are the only rows added.
Tolerance: 1e-12 relative, far below any difference a change of scene or camera makes, and
above the last-bit differences of projecting through distortion with ``cv2.projectPoints``
instead of the old separate radial distortion of the undistorted pixels, and of the C kernels of
``eyebench.paper._small`` (another order of operations than the numpy code of that time); plus
1e-12 absolute (mm or px) for the errors at zero noise. Those are rounding residues, a few ulp
of the scene's coordinates (1 ulp of 1000 mm is 1.1e-13 mm): values of 1e-13 to 2e-12 that
another order of operations changes by up to 100 % of themselves (the C kernels: by at most
9.3e-14 absolute in the captured rows). Failure flags and reasons must be identical.
"""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from eyebench.study.runner import run_job
from eyebench.study.seeds import job_rng

ROOT = Path(__file__).resolve().parents[1]
EXPECTED = pd.read_parquet(ROOT / "tests" / "expected" / "legacy_rows.parquet")
KEY = ["study", "sweep", "x", "chunk", "method", "variant", "trial", "metric"]


def jobs(study: str):
    """The captured jobs of a study: ``(sweep, x, n_trials)`` (all chunk 0)."""
    rows = EXPECTED[EXPECTED["study"] == study]
    for (sweep, x), g in rows.groupby(["sweep", "x"], sort=True):
        yield str(sweep), float(x), int(g["trial"].nunique())


def legacy_config() -> dict:
    """configs/default.yaml with configs/legacy.yaml merged over it (sweeps replaced)."""
    default = yaml.safe_load((ROOT / "configs" / "default.yaml").read_text())
    legacy = yaml.safe_load((ROOT / "configs" / "legacy.yaml").read_text())
    for study, section in legacy.items():
        for key, value in section.items():
            default[study][key] = value
    return default


@pytest.mark.parametrize("study", sorted(EXPECTED["study"].unique()))
def test_legacy_cameras_reproduce_the_old_rows(study):
    config = legacy_config()
    section = config[study]
    seed = int(config["base_seed"])
    frames = [
        run_job(study, sweep, x, 0, n, job_rng(seed, study, sweep, x, 0), section)
        for sweep, x, n in jobs(study)
    ]
    got = pd.concat(frames, ignore_index=True)
    # new rows: how far the points reach, and the lens's share of the hand-eye budget
    added = (got["metric"] == "covered_radius") | (got["variant"] == "lens")
    assert added.any()
    got = got[~added].sort_values(KEY).reset_index(drop=True)
    want = EXPECTED[EXPECTED["study"] == study].sort_values(KEY).reset_index(drop=True)
    assert len(got) == len(want)
    pd.testing.assert_frame_equal(got[KEY], want[KEY])
    assert (got["failed"] == want["failed"]).all()
    assert (got["reason"] == want["reason"]).all()
    np.testing.assert_allclose(got["value"], want["value"], rtol=1e-12, atol=1e-12)
