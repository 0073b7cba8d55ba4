"""Each study's run_chunk keeps the tidy contract and reproduces the known exact cases."""

import copy

import numpy as np
import pandas as pd
import pytest
import yaml

from eyebench.scenes import setups
from eyebench.study import dlt, eye_in_hand, locate, plan, triangulation
from eyebench.study.psi_map import error_map
from eyebench.study.runner import run_job, run_job_to_file
from eyebench.study.tidy import COLUMNS, config_hash, config_scope, read_provenance, read_tidy

CONFIG = yaml.safe_load(open("configs/default.yaml"))
MODULES = {"eye_in_hand": eye_in_hand, "dlt": dlt, "locate": locate, "triangulation": triangulation}


def _section(study, **nominal):
    s = copy.deepcopy(CONFIG[study])
    s["nominal"].update(nominal)
    return s


def _rmse(df, method, variant="", metric="err3d_mm"):
    g = df[(df["method"] == method) & (df["variant"] == variant) & (df["metric"] == metric)]
    assert len(g) > 0 and not g["failed"].any()
    return float(np.sqrt(np.mean(g["value"] ** 2)))


@pytest.mark.parametrize("study", list(MODULES))
def test_contract_and_determinism(study):
    section = CONFIG[study]
    sweep = next(iter(section["sweeps"]))
    x = section["sweeps"][sweep][1]
    a = run_job(study, sweep, x, 1, 3, np.random.default_rng(4), section)
    b = run_job(study, sweep, x, 1, 3, np.random.default_rng(4), section)
    pd.testing.assert_frame_equal(a, b)
    assert list(a.columns) == list(COLUMNS)
    first = plan.trials_per_chunk(section)
    assert sorted(a["trial"].unique()) == [first, first + 1, first + 2]
    # one row per (method, variant, metric, trial)
    assert not a.duplicated(["method", "variant", "metric", "trial"]).any()


def test_runner_writes_the_chunk_with_provenance(tmp_path):
    out = tmp_path / "chunk0.parquet"
    study = "triangulation"
    run_job_to_file(study, "sigma_px", 0.5, 0, 4, 123, CONFIG[study], CONFIG, str(out))
    df = read_tidy(out)
    assert set(df["method"]) == set(triangulation.METHOD_LABELS) | {"scene"}
    assert {"paper", "opencv", "midpoint", "optimal", "mid2", "lindstrom", "crlb"} <= set(
        df["method"]
    )
    # the hash of what determines the chunk: base_seed and the study's section
    assert read_provenance(out)["config_sha256"] == config_hash(config_scope(CONFIG, study))


def test_runner_rejects_unknown_sweep():
    with pytest.raises(ValueError, match="sweep"):
        run_job("dlt", "nope", 1.0, 0, 2, np.random.default_rng(0), CONFIG["dlt"])


def test_eye_in_hand_noise_free_is_exact_and_biases_show():
    """A pinhole lens (dist_scale = 0) and no noise: the corrected ray and OpenCV are exact."""
    df = eye_in_hand.run_chunk(
        _section("eye_in_hand", dist_scale=0.0), "sigma_px", 0.0, 0, 4, np.random.default_rng(1)
    )
    for metric in eye_in_hand.METRICS:
        assert _rmse(df, "paper", "corrected", metric) < 1e-9
        assert _rmse(df, "opencv", "", metric) < 1e-9
        assert _rmse(df, "paper", "printed", metric) > 1.0  # lens far from the base origin
        assert _rmse(df, "paper", "corrected_psi0", metric) > 1e-3  # nominal psi = 5 deg


def test_eye_in_hand_real_lens_biases_the_paper_but_not_opencv():
    """The nominal real lens (kuka_hand), no noise: OpenCV undistorts and stays exact (the
    undistortion iterates to 1e-9 of the ~0.5 m range, test_baselines_backprojection), the
    paper's corrected ray takes the distorted pixels and is off by far more than rounding."""
    df = eye_in_hand.run_chunk(
        _section("eye_in_hand"), "sigma_px", 0.0, 0, 4, np.random.default_rng(1)
    )
    for metric in eye_in_hand.METRICS:
        assert _rmse(df, "opencv", "", metric) < 1e-6
        assert _rmse(df, "paper", "corrected", metric) > 0.1
    reach = df[df["metric"] == "covered_radius"]
    assert set(reach["method"]) == {"scene"} and len(reach) == 4
    assert (reach["value"] > 0.3).all() and (reach["value"] <= 1.0).all()


def test_eye_in_hand_printed_is_exact_with_the_lens_at_the_base_origin():
    section = _section("eye_in_hand", sigma_px=0.0, psi_deg=0.0, dist_scale=0.0)
    df = eye_in_hand.run_chunk(section, "lens_distance_mm", 0.0, 0, 3, np.random.default_rng(2))
    assert _rmse(df, "paper", "printed") < 1e-9
    assert _rmse(df, "paper", "corrected_psi0") < 1e-9  # psi = 0: eq. (2-1) is the full chain
    far = eye_in_hand.run_chunk(section, "lens_distance_mm", 300.0, 0, 3, np.random.default_rng(2))
    assert _rmse(far, "paper", "printed") > 1.0


def test_eye_in_hand_camera_roll_is_the_papers_psi():
    from eyebench import paper, scenes

    rng = np.random.default_rng(5)
    q = setups.robot_pose(rng, np.deg2rad(10.0))
    cam = scenes.hand_camera(scenes.PUMA560, q)
    assert paper.paper_angles_from_matrix(cam.R)[2] == pytest.approx(np.deg2rad(10.0), abs=1e-7)


def test_triangulation_noise_free_is_exact():
    section = _section("triangulation", sigma_px=0.0)
    df = triangulation.run_chunk(section, "convergence_deg", 5.0, 0, 3, np.random.default_rng(3))
    for m in triangulation.METHODS:
        assert _rmse(df, m) < 1e-9


def test_dlt_noise_free_is_exact_and_origin_on_principal_plane_hurts_the_paper():
    section = _section("dlt", sigma_px=0.0)
    df = dlt.run_chunk(section, "n_points", 12.0, 0, 3, np.random.default_rng(4))
    for m in dlt.METHODS:
        assert _rmse(df, m, metric="reproj_px") < 1e-9
        assert _rmse(df, m, metric="err3d_mm") < 1e-9
    noisy = _section("dlt")
    bad = dlt.run_chunk(noisy, "origin_depth_mm", 0.0, 0, 5, np.random.default_rng(4))
    good = dlt.run_chunk(noisy, "origin_depth_mm", 1000.0, 0, 5, np.random.default_rng(4))
    paper_bad = bad[(bad["method"] == "paper") & (bad["metric"] == "reproj_px")]
    norm_bad = _rmse(bad, "normalized", metric="reproj_px")
    assert paper_bad["failed"].any() or np.sqrt(np.nanmean(paper_bad["value"] ** 2)) > 10 * norm_bad
    assert _rmse(good, "paper", metric="reproj_px") < 2 * _rmse(
        good, "normalized", metric="reproj_px"
    )


def test_locate_with_exact_p_and_no_noise_is_exact():
    section = _section("locate", sigma_px=0.0)
    df = locate.run_chunk(section, "known_error_mm", 0.0, 0, 3, np.random.default_rng(6))
    for m in locate.METHODS:
        assert _rmse(df, m) < 1e-9


def test_psi_map_is_zero_at_psi_zero_and_grows_with_psi():
    m = error_map({"grid_u": 5, "grid_v": 4, "psi_deg": [0.0, 5.0, 10.0]})
    g = m.groupby("psi_deg")["err_mm"].max()
    assert g[0.0] < 1e-9
    assert 0 < g[5.0] < g[10.0]


# ---- method selection (config ``<study>.methods``) -------------------------------------------

SCHEMA = yaml.safe_load(open("workflow/schemas/config.schema.yaml"))


def _labels(df: pd.DataFrame) -> pd.Series:
    """``method`` or ``method/variant``, as in the config's ``methods``."""
    return df["method"].where(df["variant"] == "", df["method"] + "/" + df["variant"])


@pytest.mark.parametrize("study", list(MODULES))
def test_the_schema_lists_exactly_the_methods_a_study_runs(study):
    enum = SCHEMA["properties"][study]["properties"]["methods"]["items"]["enum"]
    assert tuple(enum) == MODULES[study].METHOD_LABELS
    full = run_job(study, "sigma_px", 0.5, 0, 2, np.random.default_rng(5), CONFIG[study])
    # and the scene's covered_radius rows, which are no method
    assert set(_labels(full)) == {*MODULES[study].METHOD_LABELS, "scene"}


# a subset of each study's methods
SUBSETS = {
    "eye_in_hand": ["paper/corrected", "crlb"],
    "dlt": ["paper", "opencv"],
    "locate": ["true", "crlb"],
    "triangulation": ["midpoint"],
}


@pytest.mark.parametrize("study", list(MODULES))
def test_a_method_subset_runs_only_those_and_changes_none_of_their_numbers(study):
    section = copy.deepcopy(CONFIG[study])
    sweep = "sigma_px"
    full = run_job(study, sweep, 0.5, 0, 3, np.random.default_rng(6), section)
    section["methods"] = SUBSETS[study]
    part = run_job(study, sweep, 0.5, 0, 3, np.random.default_rng(6), section)
    assert set(_labels(part)) == {*SUBSETS[study], "scene"}
    kept = full[_labels(full).isin([*SUBSETS[study], "scene"])].reset_index(drop=True)
    pd.testing.assert_frame_equal(part.reset_index(drop=True), kept, check_exact=True)


@pytest.mark.parametrize("methods", [[], ["bogus"], ["paper", "bogus"]])
def test_a_bad_method_list_that_bypassed_the_schema_is_refused(methods):
    section = copy.deepcopy(CONFIG["triangulation"])
    section["methods"] = methods
    with pytest.raises(ValueError, match=r"methods: expected a non-empty list of \['paper'"):
        run_job("triangulation", "sigma_px", 0.5, 0, 2, np.random.default_rng(0), section)


def test_failed_trials_get_the_reason_the_method_raises():
    """trial_reasons reruns a failed trial with errors="raise" and keeps the exception's text."""
    from eyebench import paper, scenes
    from eyebench.study._common import trial_reasons

    cam1, cam2 = setups.converging_rig(
        {"convergence_deg": 30.0, "distance_mm": 1000.0}, scenes.FIXED_INTRINSICS
    )
    P1, P2 = paper.projection_matrix(cam1), paper.projection_matrix(cam2)
    X = np.array([[0.0, 0.0, 0.0], [10.0, 0.0, 0.0]])

    def pixels(P):
        h = (P @ np.c_[X, np.ones(len(X))].T).T
        return h[:, :2] / h[:, 2:]

    # trial 0: the rig; trial 1: both images from one camera (zero baseline, parallel rays)
    pairs = [(P2, pixels(P2)), (P1, pixels(P1))]

    def rerun(t):
        P, uv = pairs[t]
        paper.triangulate(P1, P, pixels(P1), uv, errors="raise")

    reasons = trial_reasons([False, True], rerun, "fallback")
    assert reasons[0] == "" and reasons[1].startswith("DegenerateGeometryError: ")
    assert "parallel" in reasons[1]
    assert list(trial_reasons([True], lambda t: None, "fallback")) == ["fallback"]


@pytest.mark.parametrize("sweep, x", [("calib_sigma_px", 0.2), ("budget", 0.0)])
def test_a_handeye_method_subset_changes_none_of_their_numbers(sweep, x):
    from eyebench.study import handeye as he_study

    section = copy.deepcopy(CONFIG["handeye"])
    section["n_points"] = 5
    enum = SCHEMA["properties"]["handeye"]["properties"]["methods"]["items"]["enum"]
    assert tuple(enum) == he_study.METHOD_LABELS
    full = run_job("handeye", sweep, x, 0, 2, np.random.default_rng(8), section)
    section["methods"] = ["SHAH", "oracle"]
    part = run_job("handeye", sweep, x, 0, 2, np.random.default_rng(8), section)
    assert set(part["method"]) == {"SHAH", "oracle", "calibration", "scene"}
    assert set(full["method"]) == {*he_study.METHOD_LABELS, "calibration", "scene"}
    kept = full[full["method"].isin(["SHAH", "oracle", "calibration", "scene"])]
    kept = kept.reset_index(drop=True)
    pd.testing.assert_frame_equal(part.reset_index(drop=True), kept, check_exact=True)


def test_eye_in_hand_failures_carry_the_cause_the_method_names():
    """A known height so wrong that the plane lies above the camera: the cut is behind it."""
    section = _section("eye_in_hand", known_error_mm=3000.0)
    df = eye_in_hand.run_chunk(section, "sigma_px", 0.5, 0, 6, np.random.default_rng(1))
    failed = df[df["failed"]]
    assert set(failed["method"]) == {"paper", "opencv"} and len(failed) > 0
    corrected = failed[failed["method"] == "paper"]["reason"]
    assert (
        corrected == "DegenerateGeometryError: the plane z = value lies behind the camera along "
        "the ray"
    ).all()
    assert (
        failed[failed["method"] == "opencv"]["reason"]
        == "DegenerateGeometryError: locate_with_known: the plane z = value is cut behind the "
        "camera"
    ).all()
    # the per-trial counts of the messages are dropped, so that equal causes count as one
    assert not failed["reason"].str.contains("first at index").any()
