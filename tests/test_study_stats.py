"""Summary statistics and bootstrap intervals."""

import numpy as np
import pytest
from hypothesis import example, given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from eyebench.study.stats import _stats, _stats_by_selection, crlb_efficiency, summarize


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


def _bits(a) -> np.ndarray:
    return np.asarray(a, dtype=np.float64).view(np.int64)


# Finite doubles over the whole range (subnormals and 1e308 included), -0.0 mapped to 0.0 (the
# fast path's precondition); few distinct values so that ties are common.
_finite = st.floats(allow_nan=False, allow_infinity=False).map(lambda x: x + 0.0)
_samples = st.tuples(st.integers(1, 4), st.integers(1, 60)).flatmap(
    lambda s: hnp.arrays(
        np.float64, s, elements=st.one_of(_finite, st.sampled_from([0.0, 1.0, 2.5, 1e-300]))
    )
)


@given(_samples)
@example(np.array([[3.0]]))  # n = 1: percentile's "above the last index" branch
@example(np.array([[1.0, 2.0]]))  # n = 2: gamma 0.95 >= 0.5
@example(np.array([[1.0, 2.0, 4.0]]))  # n = 3: the middle is the p95's lower neighbour
@example(np.array([[4.0, 1.0, 3.0, 2.0]]))  # n = 4: the same, even n
@example(np.arange(21.0)[None, ::-1])  # n = 21: gamma 0.0 < 0.5
@example(np.array([[2.0, 2.0, 2.0, 1.0]]))  # ties at the middle and the p95
@example(np.array([[-1.7e308, 1.7e308, 0.0]]))  # b - a overflows to inf, inf * gamma
@example(np.array([[5e-324, 1e-320, 2.2e-308, 0.0, 1e-300, 3.0]]))  # subnormals
def test_statistics_by_selection_equal_numpys_bit_for_bit(sample):
    # The same IEEE-754 operations (the mean of the same order statistics, numpy's _lerp on the
    # same neighbours and gamma) after a different selection of them: equal to the last bit on
    # any CPU, not merely close, which the study's byte-identical tables rely on.
    # overwrite=True (the bootstrap's path) partitions a copy in place: the same bits.
    with np.errstate(all="ignore"):  # squares of 1e308 overflow alike in both
        ref = _stats(sample)
        fasts = [_stats_by_selection(sample), _stats_by_selection(sample.copy(), overwrite=True)]
    for fast in fasts:
        assert fast.keys() == ref.keys()
        for name in ref:
            assert fast[name].shape == ref[name].shape, name
            nan = np.isnan(ref[name])
            assert np.array_equal(np.isnan(fast[name]), nan), name
            assert np.array_equal(_bits(fast[name])[~nan], _bits(ref[name])[~nan]), name


def test_summarize_with_signed_zeros_uses_numpys_statistics():
    # -0.0 and 0.0 in one sample: the fast path's precondition fails, numpy's two partitions
    # compute the bootstrap, so the intervals equal those of _stats resamples drawn alike.
    v = np.array([-0.0, 0.0, 1.0, 2.0, -0.0, 3.0])
    s = summarize(v, np.zeros(v.size, bool), np.random.default_rng(5), n_boot=200)
    rng = np.random.default_rng(5)
    boots = _stats(v[rng.integers(0, v.size, size=(200, v.size))])
    for name in ("median", "p95"):
        lo, hi = np.percentile(boots[name], [2.5, 97.5])
        assert _bits(s[f"{name}_lo"]) == _bits(lo) and _bits(s[f"{name}_hi"]) == _bits(hi), name


@pytest.mark.parametrize("n", [999, 1000, 8001])
def test_statistics_by_selection_equal_numpys_on_large_samples(n):
    # The sizes of the study's pooled samples (20 points x 400 trials), with ties (rounding).
    rng = np.random.default_rng(n)
    sample = np.round(rng.exponential(size=(30, n)), 2)
    ref = _stats(sample)
    for fast in (_stats_by_selection(sample), _stats_by_selection(sample.copy(), overwrite=True)):
        for name in ref:
            assert np.array_equal(_bits(fast[name]), _bits(ref[name])), name
