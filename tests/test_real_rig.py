"""The real non-coplanar rig (eyebench.real.rig): loader, k-fold protocol, pinned numbers.

A noise-free synthetic rig made by eyebench.scenes and written in the shipped format goes
through the same loader and protocol and comes back exact: that is what shows the real-data path
has no frame or convention error. The shipped data's numbers are pinned at the end.
"""

import shutil
from importlib.resources import files

import numpy as np
import pytest
import scipy.io
import yaml

from eyebench import DegenerateGeometryError, scenes
from eyebench.real._fixed import summarize_clusters
from eyebench.real.rig import (
    K_FOLDS,
    RIG_METHODS,
    load_rig,
    rig_folds,
    rig_summary,
    run_rig,
)

SHIPPED = files("eyebench") / "data" / "heikkila1997"
# A Heikkilä-like camera: 768 x 576 image, fx = fy = 1020 px (Heikkilä's calibration gives
# about 1037 px), principal point off centre, a small roll so that no axis is special.
INTR = scenes.Intrinsics(f=8.5, Ku=120.0, Kv=-120.0, u0=380.0, v0=290.0, width=768, height=576)
# Heikkilä-like radial distortion (OpenCV k1 k2 on this rig, all points: -0.218, 0.212).
DIST = (-0.2, 0.2, 0.0, 0.0, 0.0)


def two_face_rig(x_value: float = 0.069) -> tuple[np.ndarray, np.ndarray]:
    """Heikkilä's layout: a 15 mm grid (15..240 mm) on the faces Z = 0 and X = x_value."""
    g = np.arange(15.0, 241.0, 15.0)
    a, b = np.meshgrid(g, g)
    z_face = np.column_stack([a.ravel(), b.ravel(), np.zeros(a.size)])
    x_face = np.column_stack([np.full(a.size, x_value), a.ravel(), b.ravel()])
    normals = np.vstack(
        [np.tile([0.0, 0.0, -1.0], (a.size, 1)), np.tile([-1.0, 0, 0], (a.size, 1))]
    )
    return np.vstack([z_face, x_face]), normals


def write_rig(directory, points, uv, normals, size=(768, 576), name="synthetic_rig"):
    """A rig data set in the shipped format: dataset.yaml and a MATLAB file."""
    directory.mkdir(parents=True, exist_ok=True)
    scipy.io.savemat(
        directory / "rig.mat", {"data3d": np.column_stack([points, uv]), "snorm": normals}
    )
    meta = {
        "name": name,
        "kind": "rig",
        "image_size": list(size),
        "points": "rig.mat",
        "variable": "data3d",
        "normals": "snorm",
    }
    (directory / "dataset.yaml").write_text(yaml.safe_dump(meta))
    return directory


def synthetic(tmp_path, dist=None):
    points, normals = two_face_rig()
    cam = scenes.fixed_camera((-380.0, 130.0, -380.0), (110.0, 128.0, 110.0), INTR, roll=0.05)
    assert scenes.in_view(cam, points, INTR, margin=5.0).all()
    uv = scenes.true_pixels(cam, points, dist)
    return load_rig(write_rig(tmp_path / "rig", points, uv, normals))


@pytest.fixture(scope="module")
def shipped():
    return load_rig(SHIPPED)


@pytest.fixture(scope="module")
def shipped_tables(shipped):
    tidy = run_rig(shipped)
    return tidy, rig_summary(tidy).set_index(["method", "variant", "metric"])


# --- loader ----------------------------------------------------------------------------------


def test_loader_reads_the_shipped_rig(shipped):
    assert shipped.name == "heikkila1997" and shipped.image_size == (768, 576)
    assert shipped.points.shape == (491, 3) and shipped.uv.shape == (491, 2)
    # README: 246 points on the face Z = 0, 245 on the face X = 0.069 mm
    assert (shipped.known_axis == 2).sum() == 246 and (shipped.known_axis == 0).sum() == 245
    assert np.all(shipped.points[shipped.known_axis == 2, 2] == 0.0)
    np.testing.assert_allclose(shipped.points[shipped.known_axis == 0, 0], 0.06930695, atol=1e-8)
    # first row of data3d, read with scipy.io.loadmat independently
    row = scipy.io.loadmat(SHIPPED / "cademo.mat")["data3d"][0]
    np.testing.assert_array_equal(np.append(shipped.points[0], shipped.uv[0]), row)


def copy_shipped(tmp_path):
    return shutil.copytree(SHIPPED, tmp_path / "heikkila1997")


def edit_mat(directory, **changes):
    mat = scipy.io.loadmat(directory / "cademo.mat")
    mat = {k: v for k, v in mat.items() if not k.startswith("__")}
    for key, value in changes.items():
        if value is None:
            mat.pop(key)
        else:
            mat[key] = value
    scipy.io.savemat(directory / "cademo.mat", mat)


def edit_yaml(directory, **changes):
    meta = yaml.safe_load((directory / "dataset.yaml").read_text())
    for key, value in changes.items():
        if value is None:
            meta.pop(key)
        else:
            meta[key] = value
    (directory / "dataset.yaml").write_text(yaml.safe_dump(meta))


def with_row(col, row, value):
    data = scipy.io.loadmat(SHIPPED / "cademo.mat")["data3d"].copy()
    data[row, col] = value
    return data


@pytest.mark.parametrize(
    ("breakage", "message"),
    [
        (lambda d: (d / "dataset.yaml").unlink(), r"dataset\.yaml: missing"),
        (lambda d: (d / "cademo.mat").unlink(), r"cademo\.mat: missing \(named by 'points'"),
        (lambda d: edit_yaml(d, image_size=None), r"dataset\.yaml: key 'image_size' is missing"),
        (lambda d: edit_yaml(d, image_size=[768]), r"'image_size' must be \[width, height\]"),
        (lambda d: edit_yaml(d, kind="stereo"), r"'kind' is 'stereo', expected 'rig'"),
        (lambda d: edit_yaml(d, variable="data9"), r"cademo\.mat: no variable 'data9'"),
        (lambda d: edit_yaml(d, normals=None), r"dataset\.yaml: key 'normals' is missing"),
        (lambda d: edit_mat(d, data3d=with_row(0, 0, 0)[:, :4]), r"shape \(491, 4\), expected"),
        (lambda d: edit_mat(d, data3d=with_row(3, 16, np.nan)), r"'data3d', row 17: NaN"),
        (lambda d: edit_mat(d, data3d=with_row(3, 41, 800.0)), r"row 42: pixel outside the 768"),
        (lambda d: edit_mat(d, data3d=with_row(4, 99, -1.0)), r"row 100: pixel outside"),
        (lambda d: edit_mat(d, snorm=np.ones((491, 3))), r"'snorm', rows 1, 2, 3, 4, 5 and 486"),
        (lambda d: edit_mat(d, snorm=np.ones((490, 3))), r"'snorm' has shape \(490, 3\)"),
    ],
)
def test_loader_names_file_and_row_of_broken_data(tmp_path, breakage, message):
    directory = copy_shipped(tmp_path)
    breakage(directory)
    with pytest.raises(ValueError, match=message):
        load_rig(directory)


def test_loader_reads_a_text_table(tmp_path, shipped):
    directory = tmp_path / "text"
    directory.mkdir()
    normals = np.zeros((491, 3))
    normals[np.arange(491), shipped.known_axis] = -1.0
    np.savetxt(
        directory / "rig.csv",
        np.column_stack([shipped.points, shipped.uv, normals]),
        delimiter=",",
        header="X,Y,Z,u,v,nx,ny,nz",
    )
    meta = {"name": "text", "kind": "rig", "image_size": [768, 576], "points": "rig.csv"}
    (directory / "dataset.yaml").write_text(yaml.safe_dump(meta))
    data = load_rig(directory)
    np.testing.assert_array_equal(data.known_axis, shipped.known_axis)
    np.testing.assert_allclose(data.uv, shipped.uv, rtol=1e-15)


# --- protocol --------------------------------------------------------------------------------


def test_folds_partition_the_points_and_depend_only_on_the_seed():
    folds = rig_folds(491, 5, np.random.default_rng(3))
    assert sorted(np.concatenate(folds).tolist()) == list(range(491))
    assert {len(f) for f in folds} == {98, 99}
    again = rig_folds(491, 5, np.random.default_rng(3))
    assert all(np.array_equal(a, b) for a, b in zip(folds, again, strict=True))
    with pytest.raises(ValueError, match="k: expected an integer between 2"):
        rig_folds(10, 11, np.random.default_rng(0))


def test_noise_free_synthetic_rig_comes_back_exact(tmp_path):
    data = synthetic(tmp_path)
    tidy = run_rig(data)
    assert not tidy["failed"].any()
    assert set(zip(tidy["method"], tidy["variant"], strict=True)) == set(RIG_METHODS)
    assert tidy["fold"].nunique() == K_FOLDS
    # exact data: every camera model contains the truth, so the errors are rounding (the
    # optimisers stop at a Gauss-Newton gain of 1e-9 px); a frame or convention error would give
    # pixels or millimetres
    big = tidy.groupby("metric")["value"].max()
    assert big["reproj_px"] < 1e-6 and big["train_rms_px"] < 1e-6
    assert big["loc_err_mm"] < 1e-6
    # every held-out point is reprojected and located once per method
    per = tidy[tidy.metric == "loc_err_mm"].groupby(["method", "variant"])["point"]
    assert (per.nunique() == 512).all() and (per.size() == 512).all()


def test_undistorted_variant_removes_the_lens_error_of_the_paper_dlt(tmp_path):
    data = synthetic(tmp_path, DIST)
    table = rig_summary(run_rig(data)).set_index(["method", "variant", "metric"])
    rmse = table["rmse"]
    # without a lens model the distortion leaves residuals of tenths of a pixel (0.38 px here:
    # the synthetic rig covers less of the image than Heikkilä's) ...
    assert rmse["paper_dlt", "raw", "reproj_px"] > 0.1
    assert rmse["opencv", "none", "reproj_px"] > 0.1
    # ... which the models with k1 k2 (OpenCV's, and the DLT on undistorted pixels) remove
    # to rounding: the synthetic lens is exactly OpenCV's k1 k2 model
    for method, variant in [
        ("paper_dlt", "undistorted"),
        ("dlt_gold_standard", "undistorted"),
        ("opencv", "k1k2"),
        ("opencv", "k1k2p1p2k3"),
    ]:
        assert rmse[method, variant, "reproj_px"] < 1e-6
        assert rmse[method, variant, "loc_err_mm"] < 1e-6


def test_a_failing_method_is_counted_with_its_reason(tmp_path):
    data = synthetic(tmp_path)

    def coplanar(points, uv, size):
        raise DegenerateGeometryError("test: coplanar")

    tidy = run_rig(
        data,
        k=3,
        methods={
            ("broken", "raw"): coplanar,
            **{("paper_dlt", "raw"): RIG_METHODS["paper_dlt", "raw"]},
        },
    )
    broken = tidy[tidy.method == "broken"]
    assert broken["failed"].all() and broken["value"].isna().all()
    assert (broken["reason"] == "DegenerateGeometryError: test: coplanar").all()
    table = rig_summary(tidy).set_index(["method", "metric"])
    assert table.loc[("broken", "loc_err_mm"), "n_failed"] == 512
    assert np.isnan(table.loc[("broken", "loc_err_mm"), "rmse"])
    assert (
        table.loc[("broken", "loc_err_mm"), "top_reason"]
        == "DegenerateGeometryError: test: coplanar"
    )
    assert table.loc[("paper_dlt", "loc_err_mm"), "n_failed"] == 0


def test_cluster_summary_matches_numpy_and_brackets_the_estimate():
    rng = np.random.default_rng(7)
    values = [rng.gamma(2.0, 1.0, size=n) for n in (98, 99, 98, 97, 99)]
    values[2][[3, 10]] = np.nan  # two failures
    s = summarize_clusters(values, np.random.default_rng(1))
    good = np.concatenate(values)
    good = good[np.isfinite(good)]
    assert s["n"] == 491 and s["n_failed"] == 2 and s["n_clusters"] == 5
    assert s["median"] == pytest.approx(np.median(good), rel=1e-12)
    assert s["p95"] == pytest.approx(np.percentile(good, 95), rel=1e-12)
    assert s["rmse"] == pytest.approx(np.sqrt(np.mean(good**2)), rel=1e-12)
    assert s["max"] == good.max()
    for stat in ("mean", "median", "rmse", "p95"):
        assert s[f"{stat}_lo"] <= s[stat] <= s[f"{stat}_hi"]


# --- the shipped data's key numbers ------------------------------------------------------------


def test_shipped_rig_all_points_match_the_readme(shipped):
    # README (heikkila1997): a linear DLT leaves about 1 px RMS on data3d, a model with radial
    # distortion about 0.07 px. Measured here: 0.957 and 0.0732 px (OpenCV 5.1, k1 k2).
    from eyebench.baselines import calibrate_opencv, reprojection_error
    from eyebench.paper import dlt_calibrate

    P = dlt_calibrate(shipped.points, shipped.uv)
    linear = np.sqrt(np.mean(reprojection_error(P, shipped.points, shipped.uv) ** 2))
    lens = calibrate_opencv([shipped.points], [shipped.uv], shipped.image_size, "k1k2").rms
    assert 0.9 < linear < 1.0
    assert 0.065 < lens < 0.08


# Measured by run_rig(seed 0, k 5) on 2026-12-14 (OpenCV 5.1.0, numpy's PCG64 fold draw): held-out
# RMS. Tolerance 2 %: the folds are fixed by the seed, and the methods converge to 1e-4 of the
# RMS or better; a change of protocol or method moves these by more.
PINNED = {
    ("paper_dlt", "raw", "reproj_px"): 0.9739,
    ("paper_dlt", "raw", "loc_err_mm"): 0.7672,
    ("paper_dlt", "undistorted", "reproj_px"): 0.07170,
    ("paper_dlt", "undistorted", "loc_err_mm"): 0.05061,
    ("dlt_gold_standard", "raw", "reproj_px"): 0.9720,
    ("opencv", "none", "reproj_px"): 0.9707,
    ("opencv", "k1k2", "reproj_px"): 0.07401,
    ("opencv", "k1k2", "loc_err_mm"): 0.05260,
    ("opencv", "k1k2p1p2k3", "reproj_px"): 0.07314,
}


@pytest.mark.parametrize("key", list(PINNED))
def test_shipped_rig_held_out_numbers_are_pinned(shipped_tables, key):
    _, table = shipped_tables
    assert table.loc[key, "rmse"] == pytest.approx(PINNED[key], rel=0.02)
    assert table.loc[key, "n_failed"] == 0 and table.loc[key, "n_folds"] == 5
    assert table.loc[key, "unit"] == key[2].rsplit("_", 1)[1]


def test_shipped_rig_lens_model_removes_most_of_the_paper_dlt_error(shipped_tables):
    _, table = shipped_tables
    raw = table.loc[("paper_dlt", "raw", "loc_err_mm")]
    und = table.loc[("paper_dlt", "undistorted", "loc_err_mm")]
    # the intervals over folds do not overlap: the lens model is the larger part by far
    assert und["rmse_hi"] < raw["rmse_lo"]
    assert und["rmse"] < 0.1 * raw["rmse"]
