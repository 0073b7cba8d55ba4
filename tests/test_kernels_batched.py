"""The batched kernels agree with their unbatched forms (correctness only, nothing is timed).

- eyebench.paper.triangulate / backproject on N points at once against one point at a time, and
  against the truth at zero noise;
- eyebench.paper.dlt_calibrate on a batch of trials (one call) against one call per trial and
  against np.linalg.lstsq per trial; baselines.dlt_normalized batched against per trial;
- the fast paper kernels against the direct reference implementations of
  tests/_reference_kernels.py, including their failure masks;
- the benchmark harness: its peers compute the same thing, its table has the promised columns,
  and the study timing skips cleanly without a Snakefile.
"""

from __future__ import annotations

import _reference_kernels as ref
import numpy as np
import pandas as pd
import pytest

from eyebench import DegenerateGeometryError, baselines, bench, paper, scenes
from eyebench.paper import fixed

REL = 1e-9


def _rel(a, b) -> float:
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


@pytest.mark.parametrize("n", [1, 7, 300])
def test_triangulate_batch_equals_one_at_a_time_and_truth(n):
    rng = np.random.default_rng(n)
    d = bench.stereo_scene(n, rng)
    X = paper.triangulate(d["P1"], d["P2"], d["uv1"], d["uv2"])
    assert X.shape == (n, 3)
    assert _rel(X, d["points"]) < REL
    one = np.vstack(
        [
            paper.triangulate(d["P1"], d["P2"], d["uv1"][i : i + 1], d["uv2"][i : i + 1])
            for i in range(min(n, 20))
        ]
    )
    np.testing.assert_allclose(X[: len(one)], one, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("n", [1, 5, 400])
def test_backproject_batch_equals_one_at_a_time_and_truth(n):
    rng = np.random.default_rng(100 + n)
    d = bench.plane_scene(n, rng)
    X = paper.backproject(d["cam"], d["uv"], "z", 0.0, "corrected")
    np.testing.assert_allclose(X, d["points"], atol=1e-9 * 1000.0)
    one = np.vstack(
        [
            paper.backproject(d["cam"], d["uv"][i : i + 1], "z", 0.0, "corrected")
            for i in range(min(n, 20))
        ]
    )
    np.testing.assert_allclose(X[: len(one)], one, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize(
    ("n_trials", "n_points", "sigma"), [(1, 6, 0.0), (40, 12, 0.5), (25, 100, 1.0)]
)
def test_dlt_batch_equals_per_trial_and_lstsq(n_trials, n_points, sigma):
    rng = np.random.default_rng(7 * n_trials + n_points)
    d = bench.dlt_scene(n_trials, rng, n_points)
    uv = scenes.add_pixel_noise(d["uv"].reshape(-1, 2), sigma, rng).reshape(d["uv"].shape)
    P = paper.dlt_calibrate(d["points"], uv)
    assert P.shape == (n_trials, 3, 4)
    per_trial = np.stack([paper.dlt_calibrate(d["points"][t], uv[t]) for t in range(n_trials)])
    np.testing.assert_allclose(P, per_trial, rtol=1e-12, atol=1e-12 * np.abs(P).max())
    assert _rel(P, bench.dlt_loop(d["points"], uv)) < REL
    if sigma == 0.0:
        assert _rel(P, np.broadcast_to(d["P"], P.shape)) < REL


def test_dlt_batch_axes_and_masked_failures():
    rng = np.random.default_rng(3)
    d = bench.dlt_scene(6, rng, 10)
    points, uv = d["points"].copy(), d["uv"].copy()
    points[4, :, 2] = 5.0  # a coplanar trial fails alone
    P, ok = paper.dlt_calibrate(points.reshape(2, 3, 10, 3), uv.reshape(2, 3, 10, 2), errors="mask")
    assert P.shape == (2, 3, 3, 4) and ok.shape == (2, 3)
    assert ok.reshape(-1).tolist() == [True, True, True, True, False, True]
    assert np.all(np.isnan(P.reshape(6, 3, 4)[4]))
    good = [t for t in range(6) if t != 4]
    np.testing.assert_allclose(
        P.reshape(6, 3, 4)[good],
        paper.dlt_calibrate(points[good], uv[good]),
        rtol=1e-12,
        atol=1e-12,
    )


def test_dlt_normalized_batch_equals_per_trial():
    rng = np.random.default_rng(11)
    d = bench.dlt_scene(15, rng, 20)
    uv = scenes.add_pixel_noise(d["uv"].reshape(-1, 2), 0.5, rng).reshape(d["uv"].shape)
    P = baselines.dlt_normalized(d["points"], uv)
    per_trial = np.stack([baselines.dlt_normalized(d["points"][t], uv[t]) for t in range(15)])
    np.testing.assert_allclose(P, per_trial, rtol=1e-10, atol=1e-10 * np.abs(P).max())


# --- the fast kernels against the direct reference implementations -----------------------


@pytest.mark.parametrize("convergence_deg", [None, 2.0, 90.0])
@pytest.mark.parametrize("sigma", [0.0, 1.0])
def test_fast_triangulate_equals_reference(convergence_deg, sigma):
    rng = np.random.default_rng(5)
    conv = None if convergence_deg is None else np.deg2rad(convergence_deg)
    cam1, cam2 = scenes.stereo_rig(300.0, conv, 2000.0, scenes.FIXED_INTRINSICS)
    X = rng.uniform(-100.0, 100.0, (500, 3))
    P1, P2 = paper.projection_matrix(cam1), paper.projection_matrix(cam2)
    uv1 = scenes.add_pixel_noise(scenes.true_pixels(cam1, X), sigma, rng)
    uv2 = scenes.add_pixel_noise(scenes.true_pixels(cam2, X), sigma, rng)
    ours = paper.triangulate(P1, P2, uv1, uv2)
    theirs = ref.triangulate(P1, P2, uv1, uv2)
    assert _rel(ours, theirs) < REL
    if sigma == 0.0:
        assert _rel(ours, X) < REL


def test_fast_triangulate_parallel_rays_fail_like_reference():
    rng = np.random.default_rng(9)
    d = bench.stereo_scene(10, rng)
    P = d["P1"]
    with pytest.raises(DegenerateGeometryError, match="parallel"):
        paper.triangulate(P, P, d["uv1"], d["uv1"])
    with pytest.raises(DegenerateGeometryError, match="parallel"):
        ref.triangulate(P, P, d["uv1"], d["uv1"])
    X, ok = paper.triangulate(P, P, d["uv1"], d["uv1"], errors="mask")
    assert not ok.any() and np.all(np.isnan(X))
    assert paper.triangulate(P, P, np.zeros((0, 2)), np.zeros((0, 2))).shape == (0, 3)


@pytest.mark.parametrize("axis", ["x", "y", "z"])
def test_fast_backproject_equals_reference(axis):
    rng = np.random.default_rng(21)
    cam = scenes.fixed_camera(
        (50.0, -800.0, 600.0), (0.0, 0.0, 0.0), scenes.FIXED_INTRINSICS, roll=0.1
    )
    uv = rng.uniform(0.0, 1280.0, (300, 2))
    value = rng.uniform(-50.0, 50.0, 300)
    ours, ok1 = paper.backproject(cam, uv, axis, value, "corrected", errors="mask")
    theirs, ok2 = ref.backproject_corrected(cam, uv, axis, value, errors="mask")
    np.testing.assert_array_equal(ok1, ok2)
    assert ok1.any()
    np.testing.assert_allclose(ours[ok1], theirs[ok2], rtol=1e-10, atol=1e-9)
    a, ok_a = paper.backproject(cam, uv, axis, value, "corrected", True, errors="mask")
    b, ok_b = ref.backproject_corrected(cam, uv, axis, value, True, errors="mask")
    np.testing.assert_array_equal(ok_a, ok_b)
    np.testing.assert_allclose(a[ok_a], b[ok_b], rtol=1e-10, atol=1e-9)


def test_fast_backproject_failures_match_reference():
    cam = scenes.fixed_camera((0.0, -800.0, 600.0), (0.0, 0.0, 0.0), scenes.FIXED_INTRINSICS)
    uv = np.array([[cam.u0, cam.v0], [10.0, 10.0]])
    # the plane z = 2000 is above the camera, which looks down: behind along every ray
    for fn in (
        lambda e: paper.backproject(cam, uv, "z", 2000.0, "corrected", errors=e),
        lambda e: ref.backproject_corrected(cam, uv, "z", 2000.0, errors=e),
    ):
        with pytest.raises(DegenerateGeometryError, match="behind"):
            fn("raise")
        X, ok = fn("mask")
        assert not ok.any() and np.all(np.isnan(X))


@pytest.mark.parametrize("depth", [1000.0, 5.0, 0.0])
@pytest.mark.parametrize("scale", [1.0, 1e-3])
def test_fast_dlt_equals_reference(depth, scale):
    rng = np.random.default_rng(int(depth) + 3)
    d = bench.dlt_scene(30, rng, 12)
    cam = scenes.fixed_camera((0.0, -800.0, 600.0), (0.0, 0.0, 0.0), scenes.FIXED_INTRINSICS)
    origin = cam.lens_array + depth * scenes.optical_axis(cam)
    world = scale * (d["points"] - origin)
    uv = scenes.add_pixel_noise(d["uv"].reshape(-1, 2), 0.5, rng).reshape(d["uv"].shape)
    ours, ok1 = paper.dlt_calibrate(world, uv, errors="mask")
    theirs, ok2 = ref.dlt_calibrate(world, uv, errors="mask")
    np.testing.assert_array_equal(ok1, ok2)
    if ok1.any():
        assert _rel(ours[ok1], theirs[ok2]) < REL


def test_fast_dlt_coplanar_fails_like_paper():
    rng = np.random.default_rng(4)
    d = bench.dlt_scene(3, rng, 10)
    d["points"][..., 2] = 7.0
    for fn in (paper.dlt_calibrate, ref.dlt_calibrate):
        with pytest.raises(DegenerateGeometryError, match="coplanar"):
            fn(d["points"], d["uv"])
    with pytest.raises(DegenerateGeometryError, match="at least 6"):
        paper.dlt_calibrate(d["points"][:, :5], d["uv"][:, :5])


# --- the harness ---------------------------------------------------------------------------------


def test_peers_compute_the_same_as_eyebench():
    rng = np.random.default_rng(1)
    s = bench.stereo_scene(200, rng)
    assert _rel(bench.triangulate_cv(s["P1"], s["P2"], s["uv1"], s["uv2"]), s["points"]) < REL
    p = bench.plane_scene(200, rng)
    X = bench.backproject_cv(p["K"], p["cam2base_cv"], p["uv"], "z", 0.0)
    np.testing.assert_allclose(X, p["points"], atol=1e-9 * 1000.0)
    X2 = baselines.backproject_opencv(p["K"], None, p["cam2base_cv"], p["uv"], "z", 0.0)
    np.testing.assert_allclose(X, X2, atol=1e-9 * 1000.0)


def test_bench_kernels_table():
    table = bench.bench_kernels(
        np.random.default_rng(2), sizes=[200], repeats=1, log=lambda _: None
    )
    assert list(table.columns) == bench.KERNEL_COLUMNS
    assert set(table["kernel"]) == {"triangulate", "backproject", "dlt_calibrate"}
    np.testing.assert_allclose(table["ratio"], table["eyebench_s"] / table["peer_s"])
    assert (table["max_abs_diff"] < 1e-6).all()
    assert table.loc[table["kernel"] == "dlt_calibrate", "n"].item() == 200 // bench.DLT_POINTS
    targets = bench.check_targets(table)
    assert set(targets["kernel"]) == set(table["kernel"])


def test_time_study_skips_without_snakefile(tmp_path):
    messages = []
    assert bench.time_study(tmp_path, log=messages.append) is None
    assert "no Snakefile" in messages[0]


def test_main_writes_the_table_and_the_figure(tmp_path):
    out = tmp_path / "bench"
    args = ["--out", str(out), "--sizes", "100", "300", "--repeats", "1", "--no-study"]
    assert bench.main([*args, "--kernels", "triangulate", "backproject"]) == 0
    table = pd.read_csv(out / "kernels.csv")
    assert list(table.columns) == bench.KERNEL_COLUMNS
    assert sorted(set(table["kernel"])) == ["backproject", "triangulate"]
    assert (out / "kernels_throughput.png").stat().st_size > 0


def test_fast_dlt_blocks_and_shapes():
    rng = np.random.default_rng(12)
    d = bench.dlt_scene(fixed.DLT_BLOCK + 37, rng, 8)
    uv = scenes.add_pixel_noise(d["uv"].reshape(-1, 2), 0.3, rng).reshape(d["uv"].shape)
    ours = paper.dlt_calibrate(d["points"], uv)
    assert _rel(ours, ref.dlt_calibrate(d["points"], uv)) < REL
    one = paper.dlt_calibrate(d["points"][0], uv[0])
    assert one.shape == (3, 4)
    assert _rel(one, ours[0]) < 1e-12
    P, ok = paper.dlt_calibrate(
        d["points"][:4].reshape(2, 2, 8, 3), uv[:4].reshape(2, 2, 8, 2), errors="mask"
    )
    assert P.shape == (2, 2, 3, 4) and ok.shape == (2, 2) and ok.all()
