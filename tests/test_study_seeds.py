"""Per-job seeds and the job plan: stable, independent of order, unchanged by new sweep points."""

import copy

import numpy as np
import pytest
import yaml

from eyebench.study import plan
from eyebench.study.seeds import canonical_x, group_seed, job_rng, job_seed

CONFIG = yaml.safe_load(open("configs/default.yaml"))


def test_seed_is_a_pure_function_of_identity():
    a = job_seed(7, "dlt", "sigma_px", 0.5, 1)
    assert a == job_seed(7, "dlt", "sigma_px", 0.5, 1)
    assert 0 <= a < 2**63
    # the same float written differently is the same sweep point
    assert job_seed(7, "dlt", "n_points", 20, 0) == job_seed(7, "dlt", "n_points", 20.0, 0)
    assert job_seed(7, "dlt", "k1", -0.0, 0) == job_seed(7, "dlt", "k1", 0.0, 0)
    assert np.array_equal(
        job_rng(7, "dlt", "sigma_px", 0.5, 1).random(4), np.random.default_rng(a).random(4)
    )


def test_seed_is_stable_across_releases():
    # Pinned when the scheme was written (BLAKE2b-64 of "19900401|dlt|sigma_px|0.5|0", >> 1):
    # changing it silently changes every number of the study.
    import hashlib

    digest = hashlib.blake2b(b"19900401|dlt|sigma_px|0.5|0", digest_size=8).digest()
    assert job_seed(19900401, "dlt", "sigma_px", 0.5, 0) == int.from_bytes(digest, "little") >> 1


@pytest.mark.parametrize(
    "change",
    [
        {"base_seed": 8},
        {"study": "locate"},
        {"sweep": "n_points"},
        {"x": 0.5000000001},
        {"chunk": 2},
    ],
)
def test_every_part_of_the_identity_changes_the_seed(change):
    ident = {"base_seed": 7, "study": "dlt", "sweep": "sigma_px", "x": 0.5, "chunk": 1}
    assert job_seed(**ident) != job_seed(**{**ident, **change})


@pytest.mark.parametrize("bad", [{"base_seed": -1}, {"chunk": -1}, {"study": ""}, {"sweep": "a|b"}])
def test_bad_identity_is_rejected(bad):
    ident = {"base_seed": 7, "study": "dlt", "sweep": "sigma_px", "x": 0.5, "chunk": 1}
    with pytest.raises(ValueError):
        job_seed(**{**ident, **bad})


def test_canonical_x_round_trips():
    for x in (0.0, 1e-5, 0.25, 1000.0, -1000.0, 1 / 3):
        assert float(canonical_x(x)) == x


def _seeds(config):
    return {(j.study, j.sweep, canonical_x(j.x), j.chunk): j.seed for j in plan.jobs(config)}


def test_adding_a_sweep_point_changes_no_existing_seed():
    base = _seeds(CONFIG)
    more = copy.deepcopy(CONFIG)
    more["eye_in_hand"]["sweeps"]["sigma_px"].insert(0, 0.125)
    more["triangulation"]["sweeps"]["distance_mm"].append(8000.0)
    extended = _seeds(more)
    assert (
        len(extended) == len(base) + more["eye_in_hand"]["chunks"] + more["triangulation"]["chunks"]
    )
    assert all(extended[k] == v for k, v in base.items())


def test_seeds_do_not_depend_on_sweep_or_study_order():
    shuffled = copy.deepcopy(CONFIG)
    rng = np.random.default_rng(3)
    for name in plan.MC_STUDIES:
        sweeps = shuffled[name]["sweeps"]
        keys = list(sweeps)
        rng.shuffle(keys)
        shuffled[name]["sweeps"] = {k: list(rng.permutation(sweeps[k])) for k in keys}
    assert _seeds(shuffled) == _seeds(CONFIG)


def test_all_job_seeds_distinct():
    seeds = list(_seeds(CONFIG).values())
    assert len(set(seeds)) == len(seeds)


@pytest.mark.parametrize("trials,chunks", [(1000, 2), (1000, 3), (20, 1), (7, 3), (5, 8)])
def test_chunks_partition_the_trials(trials, chunks):
    section = {"trials": trials, "chunks": chunks}
    covered = []
    for k in range(chunks):
        first, n = plan.chunk_trials(section, k)
        covered += list(range(first, first + n))
    assert covered == list(range(trials))


def test_group_seed_depends_on_parts():
    assert group_seed(1, "bootstrap", "dlt", 0.5) == group_seed(1, "bootstrap", "dlt", 0.5)
    assert group_seed(1, "bootstrap", "dlt", 0.5) != group_seed(1, "bootstrap", "dlt", 0.25)


def test_default_config_has_1000_trials_per_sweep_point():
    # the documented exceptions (configs/default.yaml): handeye, a trial is a full calibration
    # (0.1-0.2 s), 40 trials per sweep point keep the study near 2 minutes on 2 cores; the
    # uncertainty study, 200 trials per point give coverage within about +-3 % (docs/uncertainty.md)
    fewer = {"handeye": 40, "uncertainty": 200}
    for name in plan.MC_STUDIES:
        assert CONFIG[name]["trials"] >= fewer.get(name, 1000), name
