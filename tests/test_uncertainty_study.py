"""The uncertainty study (eyebench.study.uncertainty): its rows, summary, figure and findings.

The summary is checked on tidy rows synthesised with a known answer (Gaussian errors whose
predicted covariance is exact, or half of it), the chunk runner on tiny sections of every
target, and the findings against the table they are read from.
"""

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from eyebench.study import uncertainty as S
from eyebench.study._common import Rows
from eyebench.study.numbers import (
    MAX_NUMBERS,
    count_numbers,
    fmt_percent,
    fmt_quantity,
    fmt_ratio,
)
from eyebench.study.tidy import check_frame

NOMINAL = {
    "eye_in_hand": dict(sigma_px=0.5, psi_deg=5.0, known_error_mm=0.0, joint_sigma_deg=0.0, k1=0.0),
    "dlt": dict(n_points=12.0, sigma_px=0.5, origin_depth_mm=1000.0, unit_scale=1.0),
    "locate": dict(sigma_px=0.5, known_error_mm=0.5, n_cal=12.0),
    "triangulation": dict(sigma_px=0.5, convergence_deg=30.0, distance_mm=1000.0, extent_mm=200.0),
    "handeye": dict(
        calib_sigma_px=0.2,
        meas_sigma_px=0.5,
        joint_sigma_deg=0.01,
        n_poses=6.0,
        rot_spread_deg=30.0,
        jitter_mm=30.0,
        known_error_mm=0.2,
        psi_deg=5.0,
    ),
}
SETUP = dict(
    board_rows=6,
    board_cols=8,
    square_mm=10.0,
    board_center_mm=[450.0, -150.0, -200.0],
    view_distance_mm=450.0,
    n_meas_poses=1,
    n_points=5,
    distortion="none",
    rms_factor=2.0,
    max_f_deviation=0.2,
)


def section(**kw):
    out = dict(
        trials=6,
        chunks=1,
        scene_seed=3,
        n_points=3,
        handeye_trials=2,
        nominal=NOMINAL,
        handeye_setup=SETUP,
        sweeps={},
    )
    out.update(kw)
    return out


@pytest.mark.parametrize(
    "sweep, x",
    [
        ("triangulation__convergence_deg", 10.0),
        ("dlt__n_points", 8.0),
        ("locate__known_error_mm", 1.0),
        ("eye_in_hand__joint_sigma_deg", 0.01),
        ("handeye__rot_spread_deg", 30.0),
    ],
)
def test_run_chunk_gives_tidy_rows_of_every_method_of_the_target(sweep, x):
    target, _ = S.split_sweep(sweep)
    df = check_frame(S.run_chunk(section(), sweep, x, 0, 6, np.random.default_rng(1)))
    labels = set(df["method"] + "/" + df["variant"])
    assert labels == set(S.LABELS[target])
    n_trials = 2 if target == "handeye" else 6
    assert df["trial"].nunique() == n_trials
    # every point has k error components and the k (k + 1) / 2 entries of its covariance
    parts = df["metric"].str.split(":", expand=True)
    names = df.assign(quantity=parts[0], point=parts[1], kind=parts[2].str[0])
    keys = ["method", "variant", "quantity", "point"]
    for _, g in names.drop_duplicates(keys + ["metric"]).groupby(keys):
        k = int((g["kind"] == "e").sum())
        assert k in (1, 2, 3)
        assert int((g["kind"] == "c").sum()) == k * (k + 1) // 2
    assert not df["failed"].any()


def test_run_chunk_selects_methods_and_rejects_unknown_sweeps():
    df = S.run_chunk(
        section(methods=["paper/propagated"]),
        "triangulation__sigma_px",
        0.5,
        0,
        4,
        np.random.default_rng(0),
    )
    assert set(df["method"] + "/" + df["variant"]) == {"paper/propagated"}
    with pytest.raises(ValueError, match="target"):
        S.split_sweep("nowhere__sigma_px")
    with pytest.raises(ValueError, match="not a parameter"):
        S.condition(section(), "dlt__nothing", 1.0)


def test_scene_is_the_same_in_every_chunk_and_the_noise_is_not():
    a = S.run_chunk(section(), "triangulation__sigma_px", 0.5, 0, 50, np.random.default_rng(1))
    b = S.run_chunk(section(), "triangulation__sigma_px", 0.5, 1, 50, np.random.default_rng(2))
    crlb = "(variant == 'crlb') & (method == 'paper') & metric.str.contains(':c')"
    # the bound depends on the scene only: equal across chunks; the errors differ
    ca = a.query(crlb, engine="python").groupby("metric")["value"].first()
    cb = b.query(crlb, engine="python").groupby("metric")["value"].first()
    pd.testing.assert_series_equal(ca, cb)
    errs = "metric.str.contains(':e')"
    assert not np.allclose(
        a.query(errs, engine="python")["value"].to_numpy(),
        b.query(errs, engine="python")["value"].to_numpy(),
    )


def synthetic_rows(scale: float, T: int = 3000, N: int = 3, seed: int = 0) -> pd.DataFrame:
    """Tidy rows of Gaussian 2D errors with predicted covariance ``scale * C``, C the truth."""
    rng = np.random.default_rng(seed)
    C = np.array([[4.0, 1.5], [1.5, 1.0]])
    rows = Rows(S.STUDY, "triangulation__sigma_px", 0.5, 0, 0)
    for i in range(N):
        e = rng.multivariate_normal(np.zeros(2), C, size=T)
        for j in range(2):
            rows.add("paper", "propagated", f"point:{i}:e{j}", e[:, j])
        for j, m in ((0, 0), (0, 1), (1, 1)):
            rows.add("paper", "propagated", f"point:{i}:c{j}{m}", np.full(T, scale * C[j, m]))
    return rows.frame()


def test_summary_of_an_exact_prediction_is_95_percent_and_trusted():
    s = S.summarize(synthetic_rows(1.0), 500, 0.95, 7)
    assert len(s) == 1
    r = s.iloc[0]
    assert (r["study"], r["target"], r["parameter"]) == ("uncertainty", "triangulation", "sigma_px")
    assert (r["sweep"], r["variant"], r["quantity"]) == (
        "triangulation__sigma_px",
        "propagated",
        "point",
    )
    assert abs(r["coverage_95"] - 0.95) < 4 * np.sqrt(0.95 * 0.05 / (3 * 3000))
    assert r["coverage_lo"] < r["coverage_95"] < r["coverage_hi"]
    # sqrt-eigenvalue ratios: standard error 1 / sqrt(2 T) = 1.3 %
    assert abs(r["ratio_min"] - 1.0) < 0.05 and abs(r["ratio_max"] - 1.0) < 0.05
    assert r["axis_deg"] < 5.0
    assert r["verdict"] == "trusted"


def test_summary_of_a_halved_prediction_is_overconfident_by_the_chi_square_amount():
    s = S.summarize(synthetic_rows(0.5), 500, 0.95, 7)
    r = s.iloc[0]
    expected = stats.chi2.cdf(0.5 * stats.chi2.ppf(0.95, 2), 2)
    assert abs(r["coverage_95"] - expected) < 4 * np.sqrt(expected * (1 - expected) / 9000)
    assert r["ratio"] == pytest.approx(np.sqrt(2.0), rel=0.05)
    assert r["verdict"] == "overconfident"


def test_findings_are_read_from_the_table():
    s = S.summarize(pd.concat([synthetic_rows(1.0), synthetic_rows(0.5, seed=1)]), 200, 0.95, 7)
    assert len(s) == 1  # same group: concatenated trials
    exact = S.summarize(synthetic_rows(1.0), 200, 0.95, 7)
    text = S.findings_from_summary(exact)
    assert "trusted at every point: paper/propagated (point)" in text[0]
    assert fmt_percent(exact["coverage_95"].iloc[0]) in text[0]
    assert text[-1].startswith("Overall 1 of 1")
    low = S.summarize(synthetic_rows(0.5), 200, 0.95, 7)
    text = S.findings_from_summary(low)
    line = next(x for x in text if "Not trusted" in x)
    assert "Not trusted: paper/propagated (point) overconfident at 0.5" in line
    assert f"coverage {_coverage(low.iloc[0])}" in line


def test_findings_carry_at_most_three_numbers_in_the_one_format():
    """Issue 15: each finding one claim with at most three numbers, by numbers.py's rule."""
    s = pd.concat(
        [
            S.summarize(synthetic_rows(1.0), 200, 0.95, 7),
            S.summarize(synthetic_rows(0.5), 200, 0.95, 7).assign(x=2.0),
            S.summarize(synthetic_rows(0.5, seed=1), 200, 0.95, 7).assign(x=3.0),
        ],
        ignore_index=True,
    )
    text = S.findings_from_summary(s)
    assert all(count_numbers(f) <= MAX_NUMBERS for f in text), text
    # two failing points of one error bar: the count and the worst point, not every point
    line = next(x for x in text if "Not trusted" in x)
    assert "at 2 points of the sweep, worst at" in line
    assert fmt_percent(S.COVERAGE_MIN) in " ".join(text)


def test_coverage_figure_is_written(tmp_path):
    s = pd.concat(
        [
            S.summarize(synthetic_rows(1.0), 100, 0.95, 7),
            S.summarize(synthetic_rows(0.5), 100, 0.95, 7).assign(x=2.0),
        ]
    )
    csv = tmp_path / "uncertainty.csv"
    s.to_csv(csv, index=False)
    S.figures(csv, ["triangulation__sigma_px"], tmp_path / "figs")
    png = tmp_path / "figs" / "triangulation__sigma_px.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(ValueError, match="no rows"):
        S.coverage_figure(s, "dlt__n_points", tmp_path / "x.png")


def test_heldout_rig_covers_95_percent_where_the_noise_model_holds():
    from eyebench import paper, scenes

    rng = np.random.default_rng(5)
    cam = scenes.fixed_camera((0.0, -800.0, 600.0), (0.0, 0.0, 0.0), scenes.FIXED_INTRINSICS)
    X = rng.uniform(-150.0, 150.0, size=(400, 3))
    uv = paper.project(cam, X) + 0.5 * rng.standard_normal((400, 2))
    folds = [np.sort(f) for f in np.array_split(rng.permutation(400), 5)]
    t = S.heldout_rig(X, uv, folds, rng, n_boot=200)
    assert set(t["method"]) == set(S.REAL_RIG_METHODS)
    for r in t.itertuples():
        assert r.n == 400
        assert abs(r.coverage_95 - 0.95) < 4 * np.sqrt(0.95 * 0.05 / 400)
        assert r.sigma_hat == pytest.approx(0.5, rel=0.1)  # 2 * 320 - 11 residual dof
        assert r.excess == pytest.approx(1.0, abs=0.1)
    # an error the model leaves out (2 px more noise on one fold's points) lowers the coverage
    noisy = uv.copy()
    noisy[folds[0]] += 2.0 * rng.standard_normal((folds[0].size, 2))
    t2 = S.heldout_rig(X, noisy, folds, rng, n_boot=0)
    assert np.all(t2["coverage_95"] < t["coverage_95"])


def test_figures_have_a_style_for_every_estimator_and_prediction():
    for label in S.METHOD_LABELS:
        est, pred = label.split("/")
        assert est in S.ESTIMATOR_COLOR and pred in S.PREDICTION_STYLE, label
        assert pred in S.PREDICTION_LABEL, label


def test_real_table_on_the_shipped_rig(tmp_path, monkeypatch):
    """The real-data job writes its table from the Heikkila rig, the stereo pairs and the
    real eye-in-hand study's fold file (as the workflow runs it: it reads the folds, it does
    not calibrate them again); the findings read it."""
    from importlib.resources import files

    from eyebench.study.findings import FindingsInput
    from eyebench.study.tidy import verify_checksum

    rig_dir = str(files("eyebench") / "data" / "heikkila1997")
    outputs = {
        "csv": tmp_path / "u.csv",
        "csv_sha256": tmp_path / "u.csv.sha256",
        "provenance": tmp_path / "u.json",
        "html": tmp_path / "u.html",
    }
    stereo_dir = str(files("eyebench") / "data" / "opencv_stereo")
    config = {
        "real_data": {
            "rig": [rig_dir],
            "stereo": [stereo_dir],
            "eye_in_hand": ["eyebench:ali2019_kuka1"],
        },
        "real_eye_in_hand": {"folds": 3},  # 3 of the KUKA set's 30 views (all: ~45 s)
        "bootstrap": {"n_resamples": 100},
        "base_seed": 1,
    }
    from eyebench.study import real_eye_in_hand

    folds = {"folds": str(tmp_path / "folds.npz"), "folds_sha256": str(tmp_path / "f.sha256")}
    hands = real_eye_in_hand.load_datasets(config)
    real_eye_in_hand.write_folds(
        {d.name: real_eye_in_hand.leave_one_view_out_with_folds(d, views=[0, 14, 29])[1]
         for d in hands},
        folds["folds"],
        real_eye_in_hand.fold_scope(hands, 3),
    )  # fmt: skip

    def calibrate(*args, **kwargs):
        raise AssertionError("the job calibrated a fold that the fold file holds")

    monkeypatch.setattr(S, "_eih_calibration", calibrate)
    S.run_real_table({}, outputs, config, reads={"folds": folds["folds"]})
    verify_checksum(outputs["csv"])
    t = pd.read_csv(outputs["csv"])
    assert list(t.columns) == S.REAL_COLUMNS
    rigs, pairs, hands = (t[t["kind"] == k] for k in ("rig", "stereo", "eye_in_hand"))
    assert list(hands["method"]) == list(S.EIH_METHODS)
    assert (hands["folds"] == 3).all() and (hands["n"] == 3 * 476).all()
    assert set(rigs["method"]) == set(S.REAL_RIG_METHODS)
    assert (rigs["n"] == 491).all() and (rigs["folds"] == 5).all()
    assert list(pairs["method"]) == ["optimal"] and pairs["n"].iloc[0] == 13 * 54
    assert t["coverage_95"].between(0, 1).all()
    assert (t["coverage_lo"] <= t["coverage_95"]).all() and (
        t["coverage_95"] <= t["coverage_hi"]
    ).all()
    text = S.real_findings(FindingsInput(None, {}, {"uncertainty_real": t}))
    # issue 15: one claim, at most three numbers, each by numbers.py's rule with its unit
    assert all(count_numbers(f) <= MAX_NUMBERS for f in text), text
    r = rigs.iloc[0]
    rig_lines = [x for x in text if x.startswith("Real rig ")]
    assert any(f"covers {_coverage(r)}" in x for x in rig_lines)
    r = pairs.iloc[0]
    assert f"holds {_coverage(r)}" in text[0]
    assert f"{fmt_ratio(r['excess'])} the predicted size" in text[1]
    r = hands.iloc[1]
    line = next(x for x in text if x.startswith("Real eye-in-hand set ali2019_kuka1"))
    assert f"covering {_coverage(r)}" in line and "do not hold" in line
    line = next(x for x in text if x.startswith("On ali2019_kuka1 the errors"))
    assert f"{fmt_ratio(r['excess'])} that region's size ({fmt_ratio(hands.iloc[0]['excess'])}" in (
        line
    )


def _coverage(r) -> str:
    """A coverage row's numbers as the findings write them (percent with interval)."""
    return fmt_quantity(
        100.0 * r["coverage_95"], "%", 100.0 * r["coverage_lo"], 100.0 * r["coverage_hi"]
    )
