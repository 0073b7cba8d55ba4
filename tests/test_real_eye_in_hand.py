"""Tests of the real eye-in-hand study (eyebench.real.eye_in_hand, eyebench.study.real_eye_in_hand).

1. A noise-free data set written by the project's own scene code (PUMA 560 poses over a board,
   the hand camera of ``eyebench.scenes``) in the real-data directory format goes through the
   leave-one-view-out protocol and comes back exact: no frame, direction, unit or corner-order
   error on the real-data path.
2. The shipped KUKA set's key numbers, pinned (values and their source below).
3. Failures are rows, the summary table and findings read the tidy rows, the figure is drawn.
"""

from __future__ import annotations

import dataclasses
import re
import shutil
import subprocess
from importlib.resources import files
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import pytransform3d.transformations as pt

from eyebench import scenes
from eyebench._workspace import copy_workflow, snakemake_executable
from eyebench.baselines import calibrate_opencv
from eyebench.handeye import board_pose, calibration_poses
from eyebench.real.eye_in_hand import (
    CALIBRATION,
    MAIN_METRIC,
    STUDY,
    VARIANTS,
    board_frame_sign,
    leave_one_view_out,
    measurement_frame,
)
from eyebench.real.eye_in_hand import HANDEYE_LABELS as METHODS
from eyebench.real.eye_in_hand_data import load_eye_in_hand, write_eye_in_hand
from eyebench.study.numbers import (
    MAX_NUMBERS,
    count_numbers,
    fmt_number,
    fmt_quantity,
    fmt_ratio,
)
from eyebench.study.real_eye_in_hand import (
    SUMMARY_COLUMNS,
    findings_lines,
    per_view_figure,
    run_table,
    summary_table,
)
from eyebench.study.tidy import check_frame

SHIPPED = Path(str(files("eyebench").joinpath("data", "ali2019_kuka1")))
ROWS, COLS, SQUARE = 6, 9, 10.0
INTR = scenes.HAND_INTRINSICS
N_VIEWS = 8
#: Exact recovery: noise-free pixels, OpenCV's Levenberg-Marquardt converges to an RMS of
#: ~1e-13 px and the hand-eye closed forms to ~1e-10 mm; 1e-6 mm (the hand-eye tests'
#: zero-noise tolerance) leaves four orders of margin and is far below any real error.
EXACT_MM = 1e-6
EXACT_PX = 1e-6
#: The variants that model the camera exactly (for distortion-free pixels).
EXACT_VARIANTS = ("paper/corrected", "paper/corrected_undistorted", "opencv")


def _synthetic_set(directory: Path, seed: int, flip: bool, dist=None) -> Path:
    """A noise-free data set of the PUMA 560's hand camera over a board, in the real format.

    ``flip`` turns the board over (its z axis then points away from the camera, as on the
    KUKA set; unflipped it points towards it), so both signs of the measurement frame run.
    """
    rng = np.random.default_rng(seed)
    corners = scenes.chessboard(ROWS, COLS, SQUARE)
    board2base = board_pose([450.0, -150.0, -200.0], 0.3, ROWS, COLS, SQUARE)
    if flip:
        turn = pt.transform_from(np.diag([1.0, -1.0, -1.0]), [0.0, (ROWS - 1) * SQUARE, 0.0])
        board2base = board2base @ turn
    poses = calibration_poses(
        rng,
        N_VIEWS,
        np.deg2rad(30.0),
        board2base=board2base,
        corners=corners,
        distance=450.0,
        jitter=30.0,
    )
    base = pt.transform(board2base, pt.vectors_to_points(corners))[:, :3]
    uv = [scenes.true_pixels(scenes.camera_from_pose(c, INTR), base, dist) for c in poses.cam2base]
    return write_eye_in_hand(
        directory,
        f"synthetic_{seed}",
        (INTR.width, INTR.height),
        ROWS,
        COLS,
        SQUARE,
        poses.flange2base,
        uv,
    )


def _values(df: pd.DataFrame, variant: str, metric: str = MAIN_METRIC) -> np.ndarray:
    return df.loc[(df["variant"] == variant) & (df["metric"] == metric), "value"].to_numpy()


# ---------------------------------------------------------------- frames


@pytest.mark.parametrize("sign", [1, -1])
def test_measurement_frame_is_a_rotation_that_puts_the_board_on_y_0(sign):
    T = measurement_frame(sign)
    np.testing.assert_allclose(T[:3, :3].T @ T[:3, :3], np.eye(3), atol=1e-15)
    assert np.linalg.det(T[:3, :3]) == pytest.approx(1.0, abs=1e-15)
    rng = np.random.default_rng(0)
    board = np.column_stack([rng.uniform(-100, 100, (5, 2)), np.zeros(5)])
    meas = pt.transform(pt.invert_transform(T), pt.vectors_to_points(board))[:, :3]
    np.testing.assert_allclose(meas[:, 1], 0.0, atol=1e-13)
    # Y is the board normal times the sign
    np.testing.assert_allclose(T[:3, 1], [0.0, 0.0, sign], atol=0)
    with pytest.raises(ValueError, match="sign"):
        measurement_frame(0)


def test_board_frame_sign_follows_the_board_normal():
    T = np.tile(np.eye(4), (3, 1, 1))  # board z along the optical axis: away from the camera
    assert board_frame_sign(T) == 1
    T[:, :3, :3] = np.diag([1.0, -1.0, -1.0])
    assert board_frame_sign(T) == -1


# ---------------------------------------------------------------- noise-free: exact


@pytest.mark.parametrize("flip", [False, True])
def test_noise_free_synthetic_set_comes_back_exact(tmp_path, flip):
    data = load_eye_in_hand(_synthetic_set(tmp_path / "set", 11, flip))
    df = leave_one_view_out(data)
    check_frame(df)
    assert not df["failed"].any(), df.loc[df["failed"], "reason"].unique()
    assert set(df["study"]) == {STUDY} and set(df["sweep"]) == {data.name}
    # every (method, variant) has one row per held-out view
    loo = df[df["metric"] == MAIN_METRIC]
    counts = loo.groupby(["method", "variant"])["trial"].nunique()
    assert len(counts) == len(METHODS) * len(VARIANTS) and (counts == N_VIEWS).all()
    for variant in EXACT_VARIANTS:
        assert _values(df, variant).max() < EXACT_MM, variant
    assert _values(df, "", "calib_rms_px").max() < EXACT_PX
    assert _values(df, "", "chain_reproj_px").max() < EXACT_PX
    assert _values(df, "", "board_scatter_mm").max() < EXACT_MM
    np.testing.assert_allclose(_values(df, "", "fx_px"), INTR.K[0, 0], rtol=1e-9)
    np.testing.assert_allclose(_values(df, "", "cy_px"), INTR.K[1, 2], rtol=1e-9)
    # the paper's model errors remain at zero noise: psi = 0 wherever the camera is rolled,
    # and the printed formula everywhere
    psi = df[(df["metric"] == "abs_psi_deg")].set_index(["method", "trial"])["value"]
    psi0 = loo[loo["variant"] == "paper/corrected_psi0"].set_index(["method", "trial"])["value"]
    rolled = psi > 0.1
    assert rolled.any()
    assert (psi0[rolled] > 1e-3).all()
    assert _values(df, "paper/printed").min() > 1.0


def test_noise_free_distorted_set_is_exact_only_with_the_lens_model(tmp_path):
    # barrel distortion: k1 = -0.3, k2 = 0.1 shifts the board corners by up to ~3 px here
    data = load_eye_in_hand(_synthetic_set(tmp_path / "set", 12, False, [-0.3, 0.1, 0, 0, 0]))
    df = leave_one_view_out(data, methods=["TSAI", "SHAH"])
    assert not df["failed"].any(), df.loc[df["failed"], "reason"].unique()
    assert set(df["method"]) == {"TSAI", "SHAH", CALIBRATION}
    for variant in ("paper/corrected_undistorted", "opencv"):
        assert _values(df, variant).max() < EXACT_MM, variant
    assert _values(df, "", "chain_reproj_px").max() < EXACT_PX
    # raw pixels: the paper has no lens model, the error is the distortion's
    assert _values(df, "paper/corrected").min() > 1e-2


# ---------------------------------------------------------------- failures and arguments


def test_hand_eye_failure_is_a_failed_row_with_its_reason(tmp_path):
    path = _synthetic_set(tmp_path / "set", 13, False)
    data = load_eye_in_hand(path)
    # the robot reports pure translations: no hand-eye method can run
    T = data.flange2base.copy()
    T[:, :3, :3] = np.eye(3)
    ids = list(data.corner_ids)
    write_eye_in_hand(path, data.name, data.image_size, ROWS, COLS, SQUARE, T, data.uv, ids)
    df = leave_one_view_out(load_eye_in_hand(path), views=[0, 3])
    check_frame(df)
    calib = df[df["method"] == CALIBRATION]
    assert not calib["failed"].any()
    methods = df[df["method"] != CALIBRATION]
    assert methods["failed"].all() and methods["value"].isna().all()
    closed = methods[methods["method"] != "REPROJ(PARK)"]
    assert closed["reason"].str.contains("DegenerateGeometryError").all()
    assert closed["reason"].str.contains("motions with a rotation").all()
    # the refinement has no closed-form start to refine
    refined = methods[methods["method"] == "REPROJ(PARK)"]
    assert len(refined) and refined["reason"].str.contains("no PARK result").all()
    assert sorted(set(df["trial"])) == [0, 3]


def test_bad_arguments(tmp_path):
    data = load_eye_in_hand(_synthetic_set(tmp_path / "set", 14, False))
    with pytest.raises(ValueError, match="methods"):
        leave_one_view_out(data, methods=["TSAI", "NOPE"])
    with pytest.raises(ValueError, match="views"):
        leave_one_view_out(data, views=[N_VIEWS])
    with pytest.raises(ValueError, match="EyeInHandData"):
        leave_one_view_out(str(tmp_path / "set"))


# ---------------------------------------------------------------- the shipped KUKA set


#: The tests that read :func:`kuka` run on one xdist worker (``--dist loadgroup``), so that the
#: module's 30 folds are computed once, not once per worker.
KUKA_GROUP = pytest.mark.xdist_group("kuka")


@pytest.fixture(scope="module")
def kuka():
    """All 30 folds of the shipped set (about 20 s of one core)."""
    data = load_eye_in_hand(SHIPPED)
    return data, leave_one_view_out(data)


#: Medians over the 30 folds of loo_err_mm, mm, from this protocol on the shipped data with
#: OpenCV 5.1.0 (eyebench 2026-12-14, the run reported in docs/real-data.md). The tolerance,
#: 1 % relative, is far above floating-point differences between CPUs (OpenCV's LM stops at
#: a relative RMS gain of 1e-4) and far below the differences between methods and variants.
PINNED_OPENCV = {
    "TSAI": 1.5216,
    "PARK": 1.5223,
    "HORAUD": 1.5218,
    "ANDREFF": 1.3455,
    "DANIILIDIS": 1.5524,
    "SHAH": 1.5208,
    # LI over the 28 folds that pass the consistency check (2.2320 over all 30 before it)
    "LI": 1.9125,
    # the refinement on reprojection error, started from PARK: slightly worse than PARK on the
    # held-out views (the robot's pose error is not in the reprojection model)
    "REPROJ(PARK)": 1.5781,
}
#: Folds whose result the truth-free consistency check of eyebench.handeye refuses on this
#: data set (LI: 15.4 fit standard deviations from the least-squares fit, limit 15).
REFUSED = {"LI": 2}
PINNED_TSAI = {
    "paper/printed": 345.709,
    "paper/corrected": 2.5433,
    "paper/corrected_psi0": 6.6975,
    "paper/corrected_psi0_undistorted": 6.1595,
    "paper/printed_robot_base": 878.147,
}


def test_kuka_all_view_calibration_rms():
    # all 30 views, k1 k2 p1 p2 k3: RMS 0.11668 px, fx 2058.85 px (same source as above)
    data = load_eye_in_hand(SHIPPED)
    objs = [data.view_points(i)[0] for i in range(data.n_views)]
    res = calibrate_opencv(objs, list(data.uv), data.image_size, "k1k2p1p2k3")
    assert res.rms == pytest.approx(0.11668, abs=2e-4)
    assert res.K[0, 0] == pytest.approx(2058.85, abs=0.5)
    assert res.K[1, 1] == pytest.approx(2059.50, abs=0.5)


@KUKA_GROUP
def test_kuka_pinned_numbers(kuka):
    _, df = kuka
    failed = df[df["failed"]]
    assert failed.groupby("method")["trial"].nunique().to_dict() == REFUSED
    assert failed["reason"].str.contains("contradicts the data").all()
    med = df.groupby(["method", "variant", "metric"])["value"].median()
    assert med[(CALIBRATION, "", "calib_rms_px")] == pytest.approx(0.11675, abs=2e-4)
    for method, value in PINNED_OPENCV.items():
        assert med[(method, "opencv", MAIN_METRIC)] == pytest.approx(value, rel=0.01), method
    for variant, value in PINNED_TSAI.items():
        assert med[("TSAI", variant, MAIN_METRIC)] == pytest.approx(value, rel=0.01), variant
    # the chain reprojects the held-out view ~19 times worse than calibration fits: 2.18 px
    assert med[("TSAI", "", "chain_reproj_px")] == pytest.approx(2.178, rel=0.01)
    assert med[("TSAI", "", "board_scatter_mm")] == pytest.approx(1.756, rel=0.01)
    assert med[("TSAI", "", "psi_deg")] == pytest.approx(-0.857, abs=0.01)


@KUKA_GROUP
def test_kuka_paper_ray_on_undistorted_pixels_equals_opencv(kuka):
    # two independent routes to the same ray: the paper's chain in the renamed board frame on
    # undistorted pixels, and OpenCV's undistortPoints and ray cut; they must agree on real
    # data to the undistortion's convergence (1e-6 px, ~1e-5 mm at 1 m)
    _, df = kuka
    a = df[df["variant"] == "paper/corrected_undistorted"].set_index(["method", "trial"])
    b = df[df["variant"] == "opencv"].set_index(["method", "trial"])
    np.testing.assert_allclose(a["value"], b.loc[a.index, "value"], rtol=0, atol=1e-4)


# ---------------------------------------------------------------- table, findings, figure


@KUKA_GROUP
def test_summary_table_findings_and_figure(tmp_path, kuka):
    data, df = kuka
    s = summary_table(df, n_boot=200, base_seed=3)
    assert list(s.columns) == SUMMARY_COLUMNS
    assert not s.duplicated(["dataset", "handeye", "variant", "metric"]).any()
    loo = s[s["metric"] == MAIN_METRIC]
    assert len(loo) == len(METHODS) * len(VARIANTS)
    assert (loo["n"] == data.n_views).all()
    assert (loo["n_failed"] == loo["handeye"].map(REFUSED).fillna(0)).all()
    assert (loo["median_lo"] <= loo["median"]).all() and (loo["median"] <= loo["median_hi"]).all()
    row = loo[(loo["handeye"] == "TSAI") & (loo["variant"] == "opencv")].iloc[0]
    v = _values(df[df["method"] == "TSAI"], "opencv")
    assert row["median"] == pytest.approx(np.median(v), rel=1e-12)
    assert row["rmse"] == pytest.approx(np.sqrt(np.mean(v**2)), rel=1e-12)
    assert row["max"] == pytest.approx(v.max(), rel=1e-12)
    # same seed, same intervals
    pd.testing.assert_frame_equal(s, summary_table(df, n_boot=200, base_seed=3))
    lines = findings_lines(s)
    failed = loo[(loo["variant"] == "opencv") & (loo["n_failed"] > 0)]
    assert len(lines) == 6 + (not failed.empty)  # a sentence naming the failing methods
    best = loo[loo["variant"] == "opencv"].sort_values("median").iloc[0]
    ci = fmt_quantity(best["median"], "mm", best["median_lo"], best["median_hi"])
    assert f"route with {best['handeye']}" in lines[0] and f"error of {ci}" in lines[0]
    # issue 15: one claim, at most three numbers, each by numbers.py's rule with its unit
    assert all(count_numbers(f) <= MAX_NUMBERS for f in lines), lines
    assert not any("n/a" in f or "e+" in f for f in lines)
    png = tmp_path / "views.png"
    per_view_figure(df, png)
    assert png.stat().st_size > 10_000
    with pytest.raises(ValueError, match="no rows"):
        per_view_figure(df, png, ["other"])


def test_only_the_printed_formula_depends_on_the_image_distance():
    # f splits fx = Ku f; the ray does not depend on it, the printed formula's image point,
    # which lies f in front of the lens, does: by less than 2 mm per mm of f on this data
    data = load_eye_in_hand(SHIPPED)
    runs = [
        leave_one_view_out(dataclasses.replace(data, image_distance_mm=f), ["TSAI"], [21])
        .query("metric == @MAIN_METRIC")
        .set_index("variant")["value"]
        for f in (10.0, 20.0)
    ]
    for variant in VARIANTS:
        diff = abs(runs[1][variant] - runs[0][variant])
        if variant.startswith("paper/printed"):
            assert 0.0 < diff < 2.0 * 10.0, variant
        else:
            assert diff < 1e-9, variant


def _outputs(d: Path) -> dict:
    names = {
        "tidy": "tidy/real_eye_in_hand.parquet",
        "tidy_csv": "tidy/real_eye_in_hand.csv",
        "csv": "tables/real_eye_in_hand.csv",
        "parquet": "tables/real_eye_in_hand.parquet",
        "html": "tables/real_eye_in_hand.html",
        "figure": "figures/real_eye_in_hand/per_view.png",
    }
    out = {k: d / v for k, v in names.items()}
    for p in out.values():
        p.parent.mkdir(parents=True, exist_ok=True)
    return {k: str(v) for k, v in out.items()}


def test_run_table_writes_every_file_from_the_configured_directories(tmp_path):
    from eyebench.study.tidy import read_tidy, verify_checksum

    a = _synthetic_set(tmp_path / "a", 15, False)
    b = _synthetic_set(tmp_path / "b", 16, True)
    config = {
        "base_seed": 5,
        "bootstrap": {"n_resamples": 50, "level": 0.9},
        "real_data": {"eye_in_hand": [str(a), str(b)]},
    }
    out = _outputs(tmp_path / "results")
    summary = run_table({}, out, config)
    for key in ("tidy", "csv", "parquet"):
        verify_checksum(out[key])
    tidy = read_tidy(out["tidy"])
    assert set(tidy["sweep"]) == {"synthetic_15", "synthetic_16"}
    assert set(summary["dataset"]) == {"synthetic_15", "synthetic_16"}
    csv = pd.read_csv(out["csv"], keep_default_na=False, na_values=[""])
    assert len(csv) == len(summary)
    assert Path(out["html"]).read_text().count("<tr") > len(summary)
    assert Path(out["figure"]).stat().st_size > 10_000


def test_run_table_checks_every_data_set_before_computing_any(tmp_path):
    a = _synthetic_set(tmp_path / "a", 15, False)
    b = _synthetic_set(tmp_path / "b", 16, False)
    (b / "corners.csv").write_text((b / "corners.csv").read_text().replace("\n0,", "\n0.5,", 1))
    config = {
        "base_seed": 5,
        "bootstrap": {"n_resamples": 50, "level": 0.9},
        "real_data": {"eye_in_hand": [str(a), str(b)]},
    }
    out = _outputs(tmp_path / "results")
    with pytest.raises(ValueError, match=r"b/corners\.csv: line 2: column 'view'"):
        run_table({}, out, config)
    assert not any(Path(p).exists() for p in out.values())
    # two data sets with one name
    config["real_data"]["eye_in_hand"] = [str(a), str(a)]
    with pytest.raises(ValueError, match="same name 'synthetic_15'"):
        run_table({}, out, config)


def test_data_dirs_default_and_relative_paths(tmp_path):
    from eyebench.study.real_eye_in_hand import DEFAULT_DIRS, data_dirs

    # the default is the package's own copy, wherever the project runs
    assert DEFAULT_DIRS == ("eyebench:ali2019_kuka1",)
    assert data_dirs({}, tmp_path) == [SHIPPED]
    assert load_eye_in_hand(data_dirs({}, tmp_path)[0]).name == "ali2019_kuka1"
    assert data_dirs({"real_data": {"eye_in_hand": ["x", "/abs/y"]}}, tmp_path) == [
        tmp_path / "x",
        Path("/abs/y"),
    ]
    with pytest.raises(ValueError, match="list of directories"):
        data_dirs({"real_data": {"eye_in_hand": "x"}})
    with pytest.raises(ValueError, match="eyebench:<name>"):
        data_dirs({"real_data": {"eye_in_hand": ["eyebench:../x"]}})


@KUKA_GROUP
def test_findings_read_the_tables_as_the_workflow_writes_them(tmp_path, kuka):
    from eyebench.study.findings import FindingsInput, read_table, real_eye_in_hand_findings
    from eyebench.study.tidy import write_csv

    _, df = kuka
    summary = summary_table(df, n_boot=100, base_seed=1)
    write_csv(summary, tmp_path / "real.csv")
    # a synthetic hand-eye summary: seam errors at three corner-noise sweep points
    rows = [
        {"study": "handeye", "sweep": "calib_sigma_px", "x": x, "method": m, "variant": v,
         "metric": "seam_mm", "median": med}
        for x, med in ((0.0, 0.05), (0.1, 0.5), (0.2, 0.9))
        for m in METHODS
        for v in ("opencv", "corrected")
    ]  # fmt: skip
    write_csv(pd.DataFrame(rows), tmp_path / "handeye.csv")
    inp = FindingsInput(
        None,
        {},
        {"real_eye_in_hand": read_table(tmp_path / "real.csv"),
         "handeye_summary": read_table(tmp_path / "handeye.csv")},
    )  # fmt: skip
    lines = real_eye_in_hand_findings(inp)
    alone = real_eye_in_hand_findings(FindingsInput(None, {}, {
        "real_eye_in_hand": read_table(tmp_path / "real.csv")}))  # fmt: skip
    # without the hand-eye summary, no comparison: two sentences fewer
    assert len(lines) == len(alone) + 2
    cv = summary[(summary["variant"] == "opencv") & (summary["metric"] == MAIN_METRIC)]
    lo, hi = cv["median"].min(), cv["median"].max()
    # calibration RMS 0.117 px is 0.083 px per coordinate: the nearest sweep point is 0.1 px
    assert "calib_sigma_px = 0.1 px" in lines[-2]
    assert "predicts a median OpenCV seam error of at most 0.5 mm" in lines[-1]
    assert f"{fmt_number(lo / 0.5)} to {fmt_ratio(hi / 0.5)} as much" in lines[-1]
    assert all(count_numbers(f) <= MAX_NUMBERS for f in lines), lines


# ---------------------------------------------------------------- the workflow


def _snakemake(work: Path, *args: str, configs=("configs/smoke.yaml",)):
    # the copy has no src/: the other real-data studies' relative default directories
    # (src/eyebench/data/...) would not be found there, so they point at the package's copies
    data = Path(str(files("eyebench").joinpath("data")))
    (work / "others.yaml").write_text(
        f"real_data:\n  rig: [{data / 'heikkila1997'}]\n  stereo: [{data / 'opencv_stereo'}]\n"
    )
    cmd = [snakemake_executable(), *args, "--configfile", configs[0], "others.yaml", *configs[1:]]
    return subprocess.run(cmd, cwd=work, capture_output=True, text=True, timeout=300)


@pytest.mark.pipeline
def test_the_workflow_builds_this_study_alone_and_refuses_a_bad_data_set(tmp_path):
    work = copy_workflow(tmp_path / "work")
    res = _snakemake(work, "-n", "results/tables/real_eye_in_hand.csv")
    assert res.returncode == 0, res.stderr
    jobs = re.findall(r"^rule (\S+):", res.stdout, re.M)
    assert jobs == ["table_real_eye_in_hand"]
    # a non-rigid pose in a listed data set: the dry run stops, naming the file and the line
    bad = tmp_path / "bad"
    shutil.copytree(SHIPPED, bad)
    lines = (bad / "RobotPosesVec.txt").read_text().splitlines()
    lines[4] = "\t".join(["1.1"] + lines[4].split()[1:])
    (bad / "RobotPosesVec.txt").write_text("\n".join(lines) + "\n")
    (work / "bad.yaml").write_text(f"real_data:\n  eye_in_hand: [{bad}]\n")
    res = _snakemake(work, "-n", configs=("configs/smoke.yaml", "bad.yaml"))
    assert res.returncode != 0
    assert re.search(r"bad/RobotPosesVec\.txt: line 5 \(view 4\): not a rigid transform",
                     res.stderr + res.stdout)  # fmt: skip
    assert not (work / "results").exists()
