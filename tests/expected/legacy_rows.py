"""Write ``legacy_rows.parquet``: tidy rows of every Monte-Carlo study with the legacy cameras.

Run once, from main's code before the camera presets (commit 0e72d54; first f41c902), as
``python tests/expected/legacy_rows.py``. For every study and every sweep point of
``configs/smoke.yaml`` (plus the old k1 = -1 of the eye-in-hand k1 sweep) it runs chunk 0 of the
job with that job's seed and a few trials, on the study's section of ``configs/default.yaml``
of that commit. ``tests/test_legacy_cameras.py`` reruns the same jobs with
``configs/legacy.yaml`` and compares.
"""

from pathlib import Path

import pandas as pd
import yaml

from eyebench.study import registry
from eyebench.study.runner import run_job
from eyebench.study.seeds import job_rng

ROOT = Path(__file__).resolve().parents[2]
OUT = Path(__file__).with_name("legacy_rows.parquet")
TRIALS = {"eye_in_hand": 3, "dlt": 3, "locate": 3, "triangulation": 3, "handeye": 1}


def jobs():
    smoke = yaml.safe_load((ROOT / "configs" / "smoke.yaml").read_text())
    for s in registry.monte_carlo_studies():
        sweeps = {k: list(v) for k, v in smoke[s.name]["sweeps"].items()}
        if s.name == "eye_in_hand":
            sweeps["k1"] = [-1.0, *sweeps["k1"]]
        for sweep, xs in sweeps.items():
            for x in xs:
                yield s.name, sweep, float(x), TRIALS[s.name]


def run(sections, base_seed):
    frames = []
    for study, sweep, x, n in jobs():
        rng = job_rng(base_seed, study, sweep, x, 0)
        frames.append(run_job(study, sweep, x, 0, n, rng, sections[study]))
    return pd.concat(frames, ignore_index=True)


if __name__ == "__main__":
    default = yaml.safe_load((ROOT / "configs" / "default.yaml").read_text())
    sections = {s.name: default[s.name] for s in registry.monte_carlo_studies()}
    for study, sec in sections.items():
        sec.setdefault("sweeps", {})
        if study == "eye_in_hand":
            sec["sweeps"]["k1"] = sorted({*sec["sweeps"]["k1"], -1.0})
    df = run(sections, int(default["base_seed"]))
    df.to_parquet(OUT, index=False)
    print(f"wrote {OUT}: {len(df)} rows")
