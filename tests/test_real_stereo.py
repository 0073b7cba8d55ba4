"""Real stereo pairs (eyebench.real.stereo): loader, leave-one-pair-out protocol, pinned numbers.

A noise-free synthetic stereo set made by eyebench.scenes (a stereo rig, chessboard views) is
written as a corners file in the directory format (the loader's alternative to images, so no
image is rendered), goes through the same loader and protocol, and comes back exact.
"""

import shutil
from importlib.resources import files

import cv2
import numpy as np
import pandas as pd
import pytest
import yaml

from eyebench import paper, scenes
from eyebench.baselines._common import camera_centre
from eyebench.real.stereo import (
    STEREO_CAMERAS,
    STEREO_TRIANGULATORS,
    StereoData,
    calibrations,
    check_stereo,
    grid_metrics,
    load_stereo,
    run_stereo,
    stereo_summary,
)

SHIPPED = files("eyebench") / "data" / "opencv_stereo"
# An OpenCV-sample-like camera: 640 x 480, fx = fy = 528 px (the sample calibrates ~533 px).
INTR = scenes.Intrinsics(f=4.4, Ku=120.0, Kv=-120.0, u0=330.0, v0=236.0, width=640, height=480)
BASELINE = 80.0  # mm
SQUARE = 25.0  # mm
# OpenCV-sample-like radial distortion (k1 k2 of the left camera: -0.29, 0.11)
DIST = (-0.25, 0.1, 0.0, 0.0, 0.0)


def synthetic_pairs(rng, n_pairs=8, dist=None):
    """Board corners of ``n_pairs`` chessboard views seen whole by both cameras of a rig."""
    cam1, cam2 = scenes.stereo_rig(BASELINE, None, 400.0, INTR)
    grid = scenes.chessboard(6, 9, SQUARE)
    left, right = [], []
    while len(left) < n_pairs:
        board2base = scenes.chessboard_views(
            rng, cam1, 1, 6, 9, SQUARE, intr=INTR, fill=(0.35, 0.55)
        )[0]
        pts = grid @ board2base[:3, :3].T + board2base[:3, 3]
        if scenes.in_view(cam2, pts, INTR, margin=10.0).all():
            left.append(scenes.true_pixels(cam1, pts, dist))
            right.append(scenes.true_pixels(cam2, pts, dist))
    return left, right


def write_corners(directory, left, right, name="synthetic_stereo", unit="mm", square=SQUARE):
    """A stereo data set in the corners-file format: dataset.yaml and corners.csv."""
    directory.mkdir(parents=True, exist_ok=True)
    rows = []
    for k, (lv, rv) in enumerate(zip(left, right, strict=True)):
        for cam, uv in (("left", lv), ("right", rv)):
            rows += [(f"p{k:02d}", cam, c, u, v) for c, (u, v) in enumerate(uv)]
    pd.DataFrame(rows, columns=["pair", "camera", "corner", "u", "v"]).to_csv(
        directory / "corners.csv", index=False, float_format="%.17g"
    )
    meta = {
        "name": name,
        "kind": "stereo",
        "image_size": [640, 480],
        "corners": "corners.csv",
        "board": {"cols": 9, "rows": 6, "square": square, "unit": unit},
    }
    (directory / "dataset.yaml").write_text(yaml.safe_dump(meta))
    return directory


@pytest.fixture(scope="module")
def shipped():
    return load_stereo(SHIPPED)


@pytest.fixture(scope="module")
def shipped_table(shipped):
    return stereo_summary(run_stereo(shipped)).set_index(["method", "variant", "metric"])


# --- loader ----------------------------------------------------------------------------------


def test_loader_detects_every_board_of_the_shipped_pairs(shipped):
    assert shipped.name == "opencv_stereo" and shipped.image_size == (640, 480)
    assert (shipped.rows, shipped.cols, shipped.square, shipped.unit) == (6, 9, 1.0, "square")
    assert shipped.left.shape == shipped.right.shape == (13, 54, 2)
    assert shipped.pairs[0] == "left01" and shipped.pairs[-1] == "left14"
    # corner 0 of left01 and right01, detected here (OpenCV 5.1, cornerSubPix half-window 5);
    # 0.05 px allows another JPEG decoder or OpenCV build, far below a corner's 19-37 px square
    np.testing.assert_allclose(shipped.left[0, 0], [244.427, 94.166], atol=0.05)
    np.testing.assert_allclose(shipped.right[0, 0], [127.903, 110.345], atol=0.05)
    # the same board corner in both images: the right camera sits to the right, so every
    # corner moves left in the right image (disparity 102..215 px)
    disparity = shipped.left[..., 0] - shipped.right[..., 0]
    assert disparity.min() > 50


def copy_shipped(tmp_path):
    return shutil.copytree(SHIPPED, tmp_path / "opencv_stereo")


def edit_yaml(directory, **changes):
    meta = yaml.safe_load((directory / "dataset.yaml").read_text())
    for key, value in changes.items():
        if value is None:
            meta.pop(key)
        else:
            meta[key] = value
    (directory / "dataset.yaml").write_text(yaml.safe_dump(meta))


def drop_last_image(directory):
    xml = (directory / "stereo_calib.xml").read_text().replace('"right14.jpg"\n', "")
    (directory / "stereo_calib.xml").write_text(xml)


@pytest.mark.parametrize(
    ("breakage", "message"),
    [
        (lambda d: edit_yaml(d, board=None), r"dataset\.yaml: key 'board' is missing"),
        (lambda d: edit_yaml(d, board={"cols": 9, "square": 1.0}), r"board 'rows' must be"),
        (lambda d: edit_yaml(d, board={"cols": 9, "rows": 6, "square": 0}), r"'square' must be"),
        (lambda d: edit_yaml(d, pairs="nothing.xml"), r"nothing\.xml: missing \(named by 'pairs'"),
        (lambda d: edit_yaml(d, corners="c.csv"), r"exactly one of 'pairs' .* and 'corners'"),
        (drop_last_image, r"stereo_calib\.xml: 25 images, expected a non-zero even count"),
        (
            lambda d: (d / "right05.jpg").unlink(),
            r"stereo_calib\.xml: entry 10 \(right image of pair 5\), .*right05\.jpg: missing",
        ),
        (
            lambda d: cv2.imwrite(str(d / "left03.jpg"), np.full((480, 640), 128, np.uint8)),
            r"left03\.jpg: chessboard of 9 x 6 inner corners not found",
        ),
        (
            lambda d: cv2.imwrite(str(d / "left01.jpg"), np.zeros((240, 320), np.uint8)),
            r"left01\.jpg: image is 320 x 240, dataset\.yaml says 640 x 480",
        ),
        (lambda d: (d / "left02.jpg").write_bytes(b"not a jpeg"), r"left02\.jpg: cannot be read"),
    ],
)
def test_loader_names_file_and_entry_of_broken_image_sets(tmp_path, breakage, message):
    directory = copy_shipped(tmp_path)
    breakage(directory)
    with pytest.raises(ValueError, match=message):
        load_stereo(directory)


def test_loader_reads_a_yaml_pair_list(tmp_path):
    directory = copy_shipped(tmp_path)
    edit_yaml(
        directory,
        pairs=[
            ["left01.jpg", "right01.jpg"],
            ["left02.jpg", "right02.jpg"],
            ["left03.jpg", "right03.jpg"],
        ],
    )
    data = load_stereo(directory)
    assert data.pairs == ["left01", "left02", "left03"] and data.left.shape == (3, 54, 2)


def corners_with(tmp_path, edit):
    left, right = synthetic_pairs(np.random.default_rng(2), n_pairs=3)
    directory = write_corners(tmp_path / "c", left, right)
    df = pd.read_csv(directory / "corners.csv", dtype={"pair": str})
    edit(df).to_csv(directory / "corners.csv", index=False)
    return directory


def set_cell(row, col, value):
    def edit(df):
        df[col] = df[col].astype(object)
        df.loc[row, col] = value
        return df

    return edit


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (set_cell(9, "u", np.nan), r"corners\.csv: line 11: 'u' is '', not finite"),
        (set_cell(20, "v", 700.0), r"corners\.csv: line 22: pixel \(.*, 700\) outside the 640"),
        (set_cell(30, "camera", "middle"), r"line 32: camera 'middle', expected"),
        (set_cell(40, "corner", 54), r"line 42: corner 54, expected an integer in 0\.\.53"),
        (set_cell(41, "corner", 40), r"line 43: corner 40 of left in pair 'p00' repeated"),
        (lambda df: df.drop(index=60), r"pair 'p00', right camera: corner 6 is missing"),
        (lambda df: df.rename(columns={"u": "x"}), r"expected the columns"),
        (lambda df: df[df.pair != "p02"], r"2 pairs, leave-one-out needs at least 3"),
    ],
)
def test_loader_names_the_line_of_a_broken_corners_file(tmp_path, edit, message):
    directory = corners_with(tmp_path, edit)
    with pytest.raises(ValueError, match=message):
        load_stereo(directory)


# --- protocol --------------------------------------------------------------------------------


def test_grid_metrics_measure_scale_and_bending():
    data = StereoData(
        "g", None, (640, 480), 6, 9, 2.0, "mm", ["a"], np.zeros((1, 54, 2)), np.zeros((1, 54, 2))
    )
    rng = np.random.default_rng(4)
    R = cv2.Rodrigues(rng.normal(size=3))[0]
    moved = data.grid @ R.T + rng.normal(size=3) * 100
    ok = np.ones(54, bool)
    exact = grid_metrics(moved, ok, data)
    assert max(np.nanmax(v) for v in exact.values()) < 1e-9  # any rigid motion: exact
    scaled = grid_metrics(1.01 * moved, ok, data)
    np.testing.assert_allclose(scaled["spacing_err"], 0.02, rtol=1e-9)  # 1 % of 2 mm squares
    bent = data.grid.copy()
    bent[:, 2] = 0.1 * (bent[:, 0] / 16.0 - 0.5) ** 2  # a shallow parabola across the board
    assert np.nanmax(grid_metrics(bent, ok, data)["planarity"]) > 1e-3
    ok[5] = False
    masked = grid_metrics(moved, ok, data)
    assert np.isnan(masked["grid_fit"][5]) and np.isfinite(masked["grid_fit"][:5]).all()


def test_noise_free_synthetic_stereo_comes_back_exact(tmp_path):
    left, right = synthetic_pairs(np.random.default_rng(11))
    data = load_stereo(write_corners(tmp_path / "s", left, right))
    tidy = run_stereo(data)
    assert not tidy["failed"].any()
    assert set(tidy["variant"]) == set(STEREO_CAMERAS)
    assert set(tidy["method"]) == set(STEREO_TRIANGULATORS)
    # exact corners: every camera model contains the truth; a frame, order or unit error
    # would show as millimetres on 25 mm squares
    big = tidy.groupby("metric")["value"].max()
    for metric in ("grid_fit", "spacing_err", "planarity"):
        assert big[metric] < 1e-6, metric
    assert big["train_rms_px"] < 1e-6
    # the pair's baseline comes back in the board's unit (mm here)
    train = np.arange(1, len(data.pairs))
    cam1, cam2, _ = STEREO_CAMERAS["stereo_calibrate"](data, train, calibrations(data, train))
    baseline = np.linalg.norm(camera_centre(cam1.P) - camera_centre(cam2.P))
    assert baseline == pytest.approx(BASELINE, rel=1e-8)


def test_lens_model_decides_the_paper_pipeline_on_distorted_synthetic_pairs(tmp_path):
    left, right = synthetic_pairs(np.random.default_rng(12), dist=DIST)
    data = load_stereo(write_corners(tmp_path / "s", left, right))
    table = stereo_summary(run_stereo(data)).set_index(["method", "variant", "metric"])
    rmse = table["rmse"]
    # the synthetic lens is OpenCV's k1 k2 model: undistorted, every camera model is exact
    for variant in ("stereo_calibrate", "paper_dlt_undistorted"):
        assert rmse["paper_3_2", variant, "grid_fit"] < 1e-6
    # the paper's DLT on the raw pixels has no lens model: a visible error (0.1 % of a square)
    assert rmse["paper_3_2", "paper_dlt", "grid_fit"] > 1e-3 * SQUARE


def test_a_triangulator_is_added_with_one_line(tmp_path):
    left, right = synthetic_pairs(np.random.default_rng(13), n_pairs=4)
    data = load_stereo(write_corners(tmp_path / "s", left, right))
    tidy = run_stereo(
        data,
        cameras={"stereo_calibrate": STEREO_CAMERAS["stereo_calibrate"]},
        triangulators={"mine": paper.triangulate},
    )
    assert set(tidy["method"]) == {"mine"} and tidy["pair"].nunique() == 4
    assert not tidy["failed"].any()


def test_a_failing_triangulator_is_counted_with_its_reason(tmp_path):
    left, right = synthetic_pairs(np.random.default_rng(14), n_pairs=3)
    data = load_stereo(write_corners(tmp_path / "s", left, right))

    def broken(P1, P2, uv1, uv2, errors="mask"):
        raise RuntimeError("test: no")

    tidy = run_stereo(
        data, cameras={"paper_dlt": STEREO_CAMERAS["paper_dlt"]}, triangulators={"broken": broken}
    )
    grid = tidy[tidy.metric != "train_rms_px"]
    assert grid["failed"].all() and (grid["reason"] == "RuntimeError: test: no").all()
    table = stereo_summary(tidy).set_index("metric")
    assert table.loc["grid_fit", "n_failed"] == 3 * 54
    assert table.loc["spacing_err", "n_failed"] == 3 * 93


# --- the shipped data's key numbers ------------------------------------------------------------

# Measured by run_stereo on 2026-12-14 (OpenCV 5.1.0): RMS over the 13 held-out pairs, squares
# (px for train_rms_px). Tolerance 3 %: the corners are detected from JPEGs (a decoder or an
# OpenCV build may move them by hundredths of a pixel); a change of protocol moves them more.
PINNED = {
    ("paper_3_2", "stereo_calibrate", "grid_fit"): 0.01799,
    ("optimal", "stereo_calibrate", "grid_fit"): 0.01799,
    ("opencv", "stereo_calibrate", "grid_fit"): 0.01815,
    ("paper_3_2", "paper_dlt", "grid_fit"): 0.1306,
    ("paper_3_2", "paper_dlt_undistorted", "grid_fit"): 0.01681,
    ("paper_3_2", "stereo_calibrate", "spacing_err"): 0.00830,
    ("paper_3_2", "paper_dlt", "spacing_err"): 0.03146,
    ("paper_3_2", "stereo_calibrate", "planarity"): 0.01390,
    ("paper_3_2", "paper_dlt", "planarity"): 0.1067,
    ("paper_3_2", "stereo_calibrate", "train_rms_px"): 0.2244,
    ("paper_3_2", "paper_dlt", "train_rms_px"): 2.068,
}


@pytest.mark.parametrize("key", list(PINNED))
def test_shipped_stereo_numbers_are_pinned(shipped_table, key):
    row = shipped_table.loc[key]
    assert row["rmse"] == pytest.approx(PINNED[key], rel=0.03)
    assert row["n_failed"] == 0 and row["n_pairs"] == 13
    assert row["unit"] == ("px" if key[2] == "train_rms_px" else "square")


def test_shipped_stereo_paper_pipeline_needs_the_lens_model(shipped_table):
    t = shipped_table
    raw = t.loc[("paper_3_2", "paper_dlt", "grid_fit")]
    und = t.loc[("paper_3_2", "paper_dlt_undistorted", "grid_fit")]
    cv = t.loc[("optimal", "stereo_calibrate", "grid_fit")]
    # the paper's section 3 as written is several times worse than OpenCV's pipeline, and the
    # intervals over held-out pairs do not overlap; with undistorted pixels it is as good
    assert raw["rmse_lo"] > 3 * cv["rmse_hi"]
    assert und["rmse_lo"] < cv["rmse_hi"] and cv["rmse_lo"] < und["rmse_hi"]


def test_check_stereo_runs_every_check_but_the_detection(tmp_path):
    check_stereo(SHIPPED)  # the shipped set passes
    directory = copy_shipped(tmp_path)
    cv2.imwrite(str(directory / "left03.jpg"), np.full((480, 640), 128, np.uint8))
    check_stereo(directory)  # a board that is not there is found only by detection
    (directory / "right05.jpg").unlink()
    with pytest.raises(ValueError, match=r"entry 10 \(right image of pair 5\)"):
        check_stereo(directory)
