"""Summary statistics and bootstrap intervals."""

import numpy as np
import pytest

from eyebench.study.stats import crlb_efficiency, summarize


@pytest.mark.parametrize("n", [50, 200])
def test_bootstrap_ci_covers_the_true_rmse(n):
    # Errors |N(0, 1)| have RMSE 1 and median 0.6745 (the half-normal median): the 95 %
    # intervals must cover them in about 95 % of repeated experiments. With 300 experiments the
    # binomial standard error of the coverage is 1.3 %, so [0.89, 0.99] is a > 4-sigma band
    # around 0.95 that still catches a broken interval (the percentile bootstrap undercovers
    # slightly for small n, hence the asymmetric lower margin).
    rng = np.random.default_rng(11)
    hits_rmse = hits_median = 0
    reps = 300
    for _ in range(reps):
        v = np.abs(rng.standard_normal(n))
        s = summarize(v, np.zeros(n, bool), rng, n_boot=400)
        hits_rmse += s["rmse_lo"] <= 1.0 <= s["rmse_hi"]
        hits_median += s["median_lo"] <= 0.6744897501960817 <= s["median_hi"]
    assert 0.89 <= hits_rmse / reps <= 0.99
    assert 0.89 <= hits_median / reps <= 0.99


def test_point_statistics_match_numpy():
    rng = np.random.default_rng(2)
    v = rng.exponential(size=101)
    s = summarize(v, np.zeros(101, bool), rng, n_boot=50)
    assert s["rmse"] == pytest.approx(np.sqrt(np.mean(v**2)), rel=1e-15)
    assert s["mean"] == pytest.approx(v.mean(), rel=1e-15)
    assert s["median"] == pytest.approx(np.median(v), rel=1e-15)
    assert s["p95"] == pytest.approx(np.percentile(v, 95), rel=1e-15)
    assert s["max"] == v.max()
    for k in ("rmse", "mean", "median", "p95"):
        assert s[f"{k}_lo"] <= s[k] <= s[f"{k}_hi"]


def test_failed_trials_are_excluded_and_counted():
    v = np.array([1.0, np.nan, 3.0, np.nan])
    failed = np.array([False, True, False, True])
    s = summarize(v, failed, np.random.default_rng(0), n_boot=20)
    assert s["n"] == 4 and s["n_failed"] == 2 and s["failure_rate"] == 0.5
    assert s["rmse"] == pytest.approx(np.sqrt(5.0), rel=1e-15)


def test_all_failed_gives_nan_statistics():
    s = summarize(np.full(3, np.nan), np.ones(3, bool), np.random.default_rng(0), n_boot=20)
    assert s["failure_rate"] == 1.0
    assert np.isnan(s["rmse"]) and np.isnan(s["rmse_lo"]) and np.isnan(s["max"])


def test_bootstrap_is_deterministic_given_the_seed():
    v = np.random.default_rng(5).random(30)
    a = summarize(v, np.zeros(30, bool), np.random.default_rng(9), n_boot=100)
    b = summarize(v, np.zeros(30, bool), np.random.default_rng(9), n_boot=100)
    assert a == b


def test_blocked_resampling_gives_the_same_intervals():
    v = np.random.default_rng(5).random(40)
    a = summarize(v, np.zeros(40, bool), np.random.default_rng(9), n_boot=100)
    b = summarize(
        v, np.zeros(40, bool), np.random.default_rng(9), n_boot=100, max_boot_elements=400
    )
    assert a == b


def test_shape_mismatch_is_rejected():
    with pytest.raises(ValueError, match="shapes differ"):
        summarize(np.ones(3), np.zeros(2, bool), np.random.default_rng(0))


def test_efficiency():
    assert crlb_efficiency(2.0, 3.0) == 1.5
    assert np.isnan(crlb_efficiency(0.0, 1.0))
    assert np.isnan(crlb_efficiency(np.nan, 1.0))
