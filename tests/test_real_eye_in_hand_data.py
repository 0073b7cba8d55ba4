"""Tests of the eye-in-hand data set loader (eyebench.real.eye_in_hand_data).

The shipped KUKA set (``eyebench/data/ali2019_kuka1``) must load with the facts of its
README; broken copies of it (one fault each) must be refused before anything runs, with a
ValueError that names the file and the line.
"""

from __future__ import annotations

import re
import shutil
from importlib.resources import files
from pathlib import Path

import numpy as np
import pytest

from eyebench.real.eye_in_hand_data import (
    DEFAULT_IMAGE_DISTANCE_MM,
    load_eye_in_hand,
    write_eye_in_hand,
)

SHIPPED = Path(str(files("eyebench").joinpath("data", "ali2019_kuka1")))


@pytest.fixture
def copy(tmp_path) -> Path:
    """A fresh copy of the shipped data set, to be broken by the test."""
    dst = tmp_path / "kuka"
    shutil.copytree(SHIPPED, dst)
    return dst


def _edit_line(path: Path, k: int, edit) -> None:
    """Replace line k (1-based) of a text file by ``edit(line)``."""
    lines = path.read_text().splitlines()
    lines[k - 1] = edit(lines[k - 1])
    path.write_text("\n".join(lines) + "\n")


def _raises(directory: Path, *patterns: str):
    with pytest.raises(ValueError) as info:
        load_eye_in_hand(directory)
    for p in patterns:
        assert re.search(p, str(info.value)), (p, str(info.value))
    return str(info.value)


# ---------------------------------------------------------------- the shipped data


def test_shipped_kuka_set_loads_with_the_facts_of_its_readme():
    d = load_eye_in_hand(SHIPPED)
    assert d.name == "ali2019_kuka1"
    assert d.n_views == 30
    assert d.image_size == (1928, 1208)
    assert (d.rows, d.cols, d.square_mm) == (17, 28, 20.0)
    assert d.image_distance_mm == DEFAULT_IMAGE_DISTANCE_MM
    assert all(len(ids) == 476 for ids in d.corner_ids)
    assert all(np.array_equal(ids, np.arange(476)) for ids in d.corner_ids)
    assert d.images[0] == "01.png" and d.images[29] == "30.png"
    # first line of RobotPosesVec.txt: translation (1.204997681, -0.808000305, 0.523998047) m
    np.testing.assert_allclose(
        d.flange2base[0, :3, 3], [1204.997681, -808.000305, 523.998047], rtol=0, atol=1e-9
    )
    # rotations made exact (the file has 9 decimals), to 1e-15
    R = d.flange2base[:, :3, :3]
    np.testing.assert_allclose(
        np.swapaxes(R, 1, 2) @ R, np.broadcast_to(np.eye(3), R.shape), atol=1e-14
    )
    # corners.csv line 2: view 0, corner 0 at (109.7493, 92.7221) px
    np.testing.assert_allclose(d.uv[0][0], [109.7493, 92.7221], rtol=0, atol=1e-12)
    obj, uv = d.view_points(3)
    assert obj.shape == (476, 3) and uv.shape == (476, 2)
    # corner (row 16, col 27) is the board point (27 * 20, 16 * 20, 0) mm
    np.testing.assert_array_equal(d.board_points[16 * 28 + 27], [540.0, 320.0, 0.0])


def test_write_then_load_round_trips(tmp_path):
    rng = np.random.default_rng(7)
    T = np.tile(np.eye(4), (5, 1, 1))
    T[:, :3, 3] = rng.uniform(-900.0, 900.0, (5, 3))
    ids = [np.sort(rng.choice(12, size=8, replace=False)) for _ in range(5)]
    uv = [rng.uniform(0.0, 600.0, (8, 2)) for _ in range(5)]
    write_eye_in_hand(tmp_path / "set", "synthetic", (640, 640), 3, 4, 12.5, T, uv, ids)
    d = load_eye_in_hand(tmp_path / "set")
    assert d.name == "synthetic" and (d.rows, d.cols, d.square_mm) == (3, 4, 12.5)
    # 17 significant digits in metres: the mm values come back to ~1e-13 mm
    np.testing.assert_allclose(d.flange2base, T, rtol=0, atol=1e-12)
    for i in range(5):
        np.testing.assert_array_equal(d.corner_ids[i], ids[i])
        np.testing.assert_allclose(d.uv[i], uv[i], rtol=1e-15)


def test_pose_unit_mm_and_optional_keys(copy):
    T = np.loadtxt(copy / "RobotPosesVec.txt").reshape(-1, 4, 4)
    T[:, :3, 3] *= 1000.0
    np.savetxt(copy / "poses_mm.txt", T.reshape(-1, 16), fmt="%.9f")
    text = (copy / "dataset.yaml").read_text().replace("RobotPosesVec.txt", "poses_mm.txt")
    (copy / "dataset.yaml").write_text(text + "pose_unit: mm\nimage_distance_mm: 12.0\n")
    d = load_eye_in_hand(copy)
    np.testing.assert_allclose(d.flange2base, load_eye_in_hand(SHIPPED).flange2base, atol=1e-6)
    assert d.image_distance_mm == 12.0


# ---------------------------------------------------------------- broken copies


@pytest.mark.parametrize("name", ["dataset.yaml", "RobotPosesVec.txt", "corners.csv"])
def test_missing_file_is_named(copy, name):
    (copy / name).unlink()
    _raises(copy, re.escape(name), "file missing")


def test_missing_directory(tmp_path):
    _raises(tmp_path / "nowhere", "nowhere", "not a directory")


@pytest.mark.parametrize("key", ["rows", "cols", "square_mm"])
def test_board_size_missing_from_dataset_yaml(copy, key):
    path = copy / "dataset.yaml"
    text = path.read_text()
    board = {"rows": "rows: 17, ", "cols": "cols: 28, ", "square_mm": ", square_mm: 20.0"}[key]
    assert board in text
    path.write_text(text.replace(board, ""))
    _raises(copy, r"dataset\.yaml", "key 'board'", f"'{key}' missing")


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("name: ali2019_kuka1", "", "key 'name' missing"),
        ("kind: eye_in_hand", "kind: stereo", "key 'kind'.*'eye_in_hand'"),
        ("image_size: [1928, 1208]", "image_size: [1928]", "key 'image_size'"),
        ("square_mm: 20.0", "square_mm: -20.0", "board.square_mm.*positive"),
        ("square_mm: 20.0", "square_mm: .nan", "board.square_mm"),
        (
            "name: ali2019_kuka1",
            "name: ali2019_kuka1\nsquare: 20",
            r"unknown key\(s\) \['square'\]",
        ),
    ],
)
def test_bad_dataset_yaml(copy, old, new, message):
    path = copy / "dataset.yaml"
    assert old in path.read_text()
    path.write_text(path.read_text().replace(old, new))
    _raises(copy, r"dataset\.yaml", message)


def test_pose_that_is_not_rigid_names_file_and_line(copy):
    # line 5: the rotation part scaled by 1.01 (a scale, not a rotation)
    def scale(line):
        x = np.array(line.split(), dtype=float).reshape(4, 4)
        x[:3, :3] *= 1.01
        return "\t".join(f"{v:.9f}" for v in x.ravel())

    _edit_line(copy / "RobotPosesVec.txt", 5, scale)
    _raises(
        copy, r"RobotPosesVec\.txt", r"line 5 \(view 4\)", "not a rigid transform", r"R\^T R - I"
    )


def test_reflection_is_not_a_rigid_transform(copy):
    def mirror(line):
        x = np.array(line.split(), dtype=float).reshape(4, 4)
        x[:3, 0] *= -1.0
        return "\t".join(f"{v:.9f}" for v in x.ravel())

    _edit_line(copy / "RobotPosesVec.txt", 2, mirror)
    _raises(copy, r"RobotPosesVec\.txt", r"line 2 \(view 1\)", "det = -1")


def test_pose_last_row_and_nan_and_field_count(copy):
    path = copy / "RobotPosesVec.txt"
    good = path.read_text()
    _edit_line(path, 3, lambda s: "\t".join(s.split()[:-1] + ["2.0"]))
    _raises(copy, r"RobotPosesVec\.txt", r"line 3 \(view 2\)", "last row")
    path.write_text(good)
    _edit_line(path, 7, lambda s: "\t".join(["nan"] + s.split()[1:]))
    _raises(copy, r"RobotPosesVec\.txt", r"line 7 \(view 6\)", "NaN")
    path.write_text(good)
    _edit_line(path, 8, lambda s: "\t".join(s.split()[:15]))
    _raises(copy, r"RobotPosesVec\.txt", r"line 8 \(view 7\)", r"expected 16 numbers .*got 15")
    path.write_text(good)
    _edit_line(path, 9, lambda s: "\t".join(["one"] + s.split()[1:]))
    _raises(copy, r"RobotPosesVec\.txt", r"line 9 \(view 8\)", "not a number")


def test_fewer_poses_than_views(copy):
    path = copy / "RobotPosesVec.txt"
    path.write_text("\n".join(path.read_text().splitlines()[:29]) + "\n")
    # corners.csv line 2 + 29 * 476 is the first corner of view 29
    _raises(
        copy,
        r"corners\.csv",
        f"line {2 + 29 * 476}",
        "view 29 has no pose",
        r"RobotPosesVec\.txt has 29 poses",
    )


def test_more_poses_than_views(copy):
    path = copy / "RobotPosesVec.txt"
    lines = path.read_text().splitlines()
    path.write_text("\n".join(lines + lines[-1:]) + "\n")
    _raises(
        copy,
        r"RobotPosesVec\.txt",
        r"corners\.csv",
        "pose count does not match",
        "31 poses",
        r"view\(s\) \[30\] have no corners",
    )


def test_blank_lines_of_the_poses_file_are_skipped_but_counted(copy):
    path = copy / "RobotPosesVec.txt"
    lines = path.read_text().splitlines()
    path.write_text("\n".join(lines[:3] + [""] + lines[3:]) + "\n")
    assert load_eye_in_hand(copy).n_views == 30

    def scale(line):
        return "\t".join(["2.0"] + line.split()[1:])

    _edit_line(path, 6, scale)  # file line 6 is view 4 after the blank line 4
    _raises(copy, r"line 6 \(view 4\)")


@pytest.mark.parametrize(
    ("column", "value", "message"),
    [
        ("u", "1928.2", r"outside the 1928 x 1208 image"),
        ("v", "-0.7", r"outside the 1928 x 1208 image"),
        ("u", "nan", "NaN"),
        ("v", "", "NaN, infinite or not a number"),
        ("row", "17", r"row 17 outside the board \(0 \.\. 16"),
        ("col", "-1", r"col -1 outside the board"),
        ("row", "1.5", r"column 'row': expected an integer"),
        ("corner", "3", r"corner 3 is not row \* cols \+ col"),
        ("view", "x", r"column 'view': expected an integer"),
    ],
)
def test_bad_corner_names_file_and_line(copy, column, value, message):
    path = copy / "corners.csv"
    header = path.read_text().splitlines()[0].split(",")
    j = header.index(column)
    k = 1000  # a line in view 2

    def edit(line):
        fields = line.split(",")
        fields[j] = value
        return ",".join(fields)

    _edit_line(path, k, edit)
    _raises(copy, r"corners\.csv", f"line {k}", message)


def test_repeated_corner(copy):
    path = copy / "corners.csv"
    lines = path.read_text().splitlines()
    lines[10] = lines[9]  # line 11 repeats line 10
    path.write_text("\n".join(lines) + "\n")
    _raises(copy, r"corners\.csv", "line 11", r"lists corner \(row 0, col 8\) twice")


def test_missing_column(copy):
    path = copy / "corners.csv"
    text = path.read_text().splitlines()
    text[0] = text[0].replace(",v", ",vv")
    path.write_text("\n".join(text) + "\n")
    _raises(copy, r"corners\.csv", "line 1", r"column\(s\) \['v'\] missing")


def test_view_with_too_few_corners(copy):
    path = copy / "corners.csv"
    lines = path.read_text().splitlines()
    # keep 5 corners of view 0 (lines 2..6), drop the rest of it
    path.write_text("\n".join(lines[:6] + lines[1 + 476 :]) + "\n")
    _raises(copy, r"corners\.csv", "view 0 has 5 corners")


def test_subset_of_corners_is_accepted(copy):
    path = copy / "corners.csv"
    lines = path.read_text().splitlines()
    # view 0 without its first 100 corners
    path.write_text("\n".join(lines[:1] + lines[101:]) + "\n")
    d = load_eye_in_hand(copy)
    np.testing.assert_array_equal(d.corner_ids[0], np.arange(100, 476))
    assert len(d.corner_ids[1]) == 476
