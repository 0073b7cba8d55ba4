"""The C kernels of eyebench.paper._small equal the readable forms of the equations.

``paper.triangulate``, ``paper.backproject(..., "corrected")`` and ``paper.dlt_calibrate`` take
the C kernel for float64 C-ordered input (docs/performance.md). Each test runs the same input
on the C path and on the readable numpy path (``_paths.on_path``) and asserts:

- the same outcome in ``errors="raise"`` mode: the same result, or the same exception type and
  message;
- the same ``ok`` mask in ``errors="mask"`` mode, NaN on the same rows, and the other rows equal
  to :data:`REL` relative to the largest output;

on random scenes (Hypothesis: random rigs, cameras, every axis, psi_zero, scalar and per-point
values, DLT batches of 6 to 40 points) and on each failure case: parallel rays, zero baseline,
points behind a camera, rays parallel to the known plane, planes behind the camera, coplanar,
collinear and rank-deficient DLT points, the world origin on the principal plane, overflow, and
NaN/inf or ill-shaped input, which keeps the ValueError messages of the checked path. Nothing is
timed.
"""

from __future__ import annotations

import numpy as np
import pytest
from _paths import compiled, on_path, readable
from hypothesis import example, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from eyebench import bench, paper, scenes
from eyebench.paper import _kernels, _small, eye_in_hand, fixed

# The C kernels compute the readable forms' equations in another order of operations (the DLT
# also by another, equally backward-stable QR): they differ by ~cond * 1e-16, and the scenes
# here stay below cond ~ 1e6 (the same bound as tests/test_kernels_batched.py).
REL = 1e-9

SETTINGS = settings(max_examples=60, deadline=None)


def _outcome(path, fn, *args, **kwargs):
    """``path(fn, ...)``'s result, or the type and message of the ValueError it raised."""
    try:
        return path(fn, *args, **kwargs), None
    except ValueError as exc:  # DegenerateGeometryError included
        return None, (type(exc), str(exc))


def _assert_close(a: np.ndarray, b: np.ndarray) -> None:
    """Same shape, NaN at the same places, the rest equal to REL of the largest |entry|."""
    assert a.shape == b.shape
    np.testing.assert_array_equal(np.isnan(a), np.isnan(b))
    good = ~np.isnan(b)
    if good.any():
        scale = np.max(np.abs(b[good]))
        assert np.max(np.abs(a[good] - b[good])) <= REL * scale


def assert_same(fn, *args, **kwargs):
    """The C path and the readable path give the same outcome in both ``errors`` modes.

    Returns the C path's ``(result, ok)`` of the mask mode.
    """
    ours, our_error = _outcome(compiled, fn, *args, **kwargs)
    theirs, their_error = _outcome(readable, fn, *args, **kwargs)
    assert our_error == their_error
    if our_error is None:
        _assert_close(ours, theirs)
    X, ok = compiled(fn, *args, errors="mask", **kwargs)
    Y, ok2 = readable(fn, *args, errors="mask", **kwargs)
    np.testing.assert_array_equal(ok, ok2)
    _assert_close(X, Y)
    return X, ok


def _message(fn, *args, **kwargs):
    with pytest.raises(ValueError) as info:
        fn(*args, **kwargs)
    return str(info.value)


# --- the C path is the one taken ---------------------------------------------------------------


def _refuse(*args, **kwargs):
    raise AssertionError("the numpy path was taken")


def test_small_calls_take_the_c_kernel(monkeypatch):
    rng = np.random.default_rng(1)
    d = bench.stereo_scene(10, rng)
    p = bench.plane_scene(10, rng)
    q = bench.dlt_scene(1, rng, 10)
    for name in ("_triangulate_checked", "triangulation_equations", "_dlt_checked"):
        monkeypatch.setattr(fixed, name, _refuse)
    monkeypatch.setattr(fixed, "dlt_equations", _refuse)
    for name in ("_backproject_checked", "corrected_ray_cut", "pixel_to_base_matrix"):
        monkeypatch.setattr(eye_in_hand, name, _refuse)
    for name in ("triangulate_normal", "dlt_blocks", "cut_plane", "cut_rays"):
        monkeypatch.setattr(_kernels, name, _refuse)
    X = paper.triangulate(d["P1"], d["P2"], d["uv1"], d["uv2"])
    assert np.max(np.abs(X - d["points"])) < 1e-9 * 1000.0
    X, ok = paper.triangulate(d["P1"], d["P1"], d["uv1"], d["uv1"], errors="mask")  # parallel
    assert not ok.any()
    B = paper.backproject(p["cam"], p["uv"], "z", 0.0, "corrected")
    assert np.max(np.abs(B - p["points"])) < 1e-9 * 1000.0
    B, ok = paper.backproject(p["cam"], p["uv"], "z", np.zeros(10), "corrected", True, "mask")
    assert ok.all()
    P = paper.dlt_calibrate(q["points"][0], q["uv"][0])
    assert np.max(np.abs(P - q["P"])) < 1e-9 * np.abs(q["P"]).max()
    P, ok = paper.dlt_calibrate(q["points"], q["uv"], errors="mask")
    assert P.shape == (1, 3, 4) and ok.tolist() == [True]


def test_other_inputs_take_the_checked_path_with_the_same_result(monkeypatch):
    # lists, float32, other strides: the checked numpy path (the C kernel declines them)
    rng = np.random.default_rng(2)
    d = bench.stereo_scene(12, rng)
    p = bench.plane_scene(12, rng)
    q = bench.dlt_scene(2, rng, 12)
    taken = []
    for module, name in (
        (fixed, "_triangulate_checked"),
        (fixed, "_dlt_checked"),
        (eye_in_hand, "_backproject_checked"),
    ):
        original = getattr(module, name)
        monkeypatch.setattr(
            module, name, lambda *a, _f=original, _n=name: taken.append(_n) or _f(*a)
        )
    X = paper.triangulate(d["P1"], d["P2"], d["uv1"], d["uv2"])
    assert taken == []
    wide = np.zeros((12, 4))
    wide[:, ::2] = d["uv1"]
    for uv1 in (d["uv1"].tolist(), wide[:, ::2], np.asfortranarray(d["uv1"])):
        _assert_close(paper.triangulate(d["P1"], d["P2"], uv1, d["uv2"]), X)
    single = d["uv1"].astype(np.float32)  # float32 pixels: rounded to 1e-7 relative
    np.testing.assert_allclose(paper.triangulate(d["P1"], d["P2"], single, d["uv2"]), X, atol=1.0)
    assert taken.count("_triangulate_checked") == 4
    B = paper.backproject(p["cam"], p["uv"], "z", 0.0, "corrected")
    np.testing.assert_allclose(
        paper.backproject(p["cam"], p["uv"].tolist(), "z", 0, "corrected"), B, rtol=1e-12
    )
    assert taken.count("_backproject_checked") == 1
    P = paper.dlt_calibrate(q["points"], q["uv"])
    np.testing.assert_allclose(
        paper.dlt_calibrate(q["points"].tolist(), q["uv"]), P, rtol=1e-9, atol=1e-12
    )
    assert taken.count("_dlt_checked") == 1


# --- triangulation, eq. (3-2) ----------------------------------------------------------------


@SETTINGS
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(1, 60),
    baseline=st.floats(1.0, 1000.0),
    convergence=st.one_of(st.none(), st.floats(0.0, 1.5)),
    sigma=st.sampled_from([0.0, 0.5, 5.0]),
    scales=st.tuples(st.sampled_from([1.0, -2.5, 1e-6]), st.sampled_from([1.0, -1.0, 3e5])),
)
@example(seed=0, n=10, baseline=300.0, convergence=None, sigma=0.0, scales=(1.0, 1.0))
def test_c_triangulate_equals_readable(seed, n, baseline, convergence, sigma, scales):
    rng = np.random.default_rng(seed)
    cam1, cam2 = scenes.stereo_rig(baseline, convergence, 1500.0, scenes.FIXED_INTRINSICS)
    # points around the rig, some behind a camera (P of any scale and sign)
    X = rng.uniform(-3000.0, 3000.0, (n, 3))
    P1 = scales[0] * paper.projection_matrix(cam1)
    P2 = scales[1] * paper.projection_matrix(cam2)
    uv1 = _homogeneous_pixels(P1, X) + rng.normal(0.0, sigma, (n, 2))
    uv2 = _homogeneous_pixels(P2, X) + rng.normal(0.0, sigma, (n, 2))
    assert_same(paper.triangulate, P1, P2, uv1, uv2)


def _homogeneous_pixels(P: np.ndarray, X: np.ndarray) -> np.ndarray:
    """The pixels of base points by P (also of points behind the camera)."""
    h = np.column_stack([X, np.ones(len(X))]) @ P.T
    return h[:, :2] / h[:, 2:]


def test_c_triangulate_failure_cases_like_readable():
    rng = np.random.default_rng(3)
    d = bench.stereo_scene(10, rng)
    P1, P2, uv1, uv2 = d["P1"], d["P2"], d["uv1"], d["uv2"]
    # parallel rays: the same camera twice
    X, ok = assert_same(paper.triangulate, P1, P1, uv1, uv1)
    assert not ok.any()
    assert "parallel" in _message(compiled, paper.triangulate, P1, P1, uv1, uv1)
    # zero baseline: two cameras at one lens centre, turned; exact pixels of the same points
    cam_a = scenes.fixed_camera((0.0, -800.0, 600.0), (0.0, 0.0, 0.0), scenes.FIXED_INTRINSICS)
    cam_b = scenes.fixed_camera((0.0, -800.0, 600.0), (60.0, 0.0, 0.0), scenes.FIXED_INTRINSICS)
    pts = rng.uniform(-50.0, 50.0, (10, 3))
    Pa, Pb = paper.projection_matrix(cam_a), paper.projection_matrix(cam_b)
    X, ok = assert_same(
        paper.triangulate, Pa, Pb, scenes.true_pixels(cam_a, pts), scenes.true_pixels(cam_b, pts)
    )
    assert not ok.any()
    # behind both cameras: the pixels of points mirrored through the lens centres
    behind = 2.0 * cam_a.lens_array - pts
    X, ok = assert_same(
        paper.triangulate, P1, P2, _homogeneous_pixels(P1, behind), _homogeneous_pixels(P2, behind)
    )
    assert not ok.any()
    assert "behind a camera" in _message(compiled, paper.triangulate, P1, P2, *(
        _homogeneous_pixels(P, behind) for P in (P1, P2)))  # fmt: skip
    # a mix, one row each: good, parallel-free behind, overflowing pixels
    mixed1, mixed2 = uv1.copy(), uv2.copy()
    mixed1[3] = _homogeneous_pixels(P1, behind[3:4])[0]
    mixed2[3] = _homogeneous_pixels(P2, behind[3:4])[0]
    mixed1[5], mixed2[5] = [1e200, -1e200], [1e200, 1e200]
    mixed1[7], mixed2[7] = [1e300, 1e300], [-1e300, 1e300]
    X, ok = assert_same(paper.triangulate, P1, P2, mixed1, mixed2)
    assert ok[[0, 1, 2, 4, 6, 8, 9]].all() and not ok[3]
    # projection matrices so small or large that det P[:, :3] under- or overflows
    for scale in (1e-120, 1e120):
        X, ok = assert_same(paper.triangulate, scale * P1, scale * P2, uv1, uv2)
        assert ok.all()
    # no points
    assert compiled(paper.triangulate, P1, P2, np.zeros((0, 2)), np.zeros((0, 2))).shape == (0, 3)


@pytest.mark.parametrize(
    ("arg", "bad", "message"),
    [
        (2, np.nan, "uv1: contains 1 NaN or infinite value(s)"),
        (3, np.inf, "uv2: contains 1 NaN or infinite value(s)"),
        (0, -np.inf, "P1: contains 1 NaN or infinite value(s)"),
        (1, np.nan, "P2: contains 1 NaN or infinite value(s)"),
    ],
)
def test_c_triangulate_nan_input_keeps_the_message(arg, bad, message):
    d = bench.stereo_scene(10, np.random.default_rng(4))
    args = [d["P1"].copy(), d["P2"].copy(), d["uv1"].copy(), d["uv2"].copy()]
    args[arg][1, 1] = bad
    for path in (compiled, readable):
        assert _message(path, paper.triangulate, *args) == message
    args[2] = d["uv1"][:5]
    assert _message(compiled, paper.triangulate, *args) == _message(
        readable, paper.triangulate, *args
    )


def test_c_triangulate_declines_what_it_does_not_take():
    d = bench.stereo_scene(4, np.random.default_rng(5))
    out, code = np.empty((4, 3)), np.empty(4, np.uint8)
    tols = (fixed.PARALLEL_DET_TOL, fixed._RESCALE_BELOW)
    good = (d["P1"], d["P2"], d["uv1"], d["uv2"])
    assert _small.triangulate(*good, out, code, *tols) == _small.ALL_OK
    bad_inputs = [
        (d["P1"].T.copy(), d["P2"], d["uv1"], d["uv2"]),  # shape (4, 3)
        (d["P1"], d["P2"], d["uv1"].astype(np.float32), d["uv2"]),
        (d["P1"], d["P2"], np.asfortranarray(d["uv1"]), d["uv2"]),
        (d["P1"], d["P2"], d["uv1"], d["uv2"][:3]),
        (d["P1"].tolist(), d["P2"], d["uv1"], d["uv2"]),
        (d["P1"], d["P2"], np.where(d["uv1"] > 0, np.nan, d["uv1"]), d["uv2"]),
    ]
    for args in bad_inputs:
        assert _small.triangulate(*args, out, code, *tols) == _small.UNSUITABLE
    assert _small.triangulate(*good, out[:3], code, *tols) == _small.UNSUITABLE
    assert _small.triangulate(*good, out, code.astype(bool), *tols) == _small.UNSUITABLE


# --- the corrected back-projection -----------------------------------------------------------


cameras = st.builds(
    paper.PaperCamera,
    theta=st.floats(-np.pi, np.pi),
    phi=st.floats(-np.pi, np.pi),
    psi=st.floats(-np.pi, np.pi),
    lens=st.tuples(*[st.floats(-1000.0, 1000.0)] * 3),
    f=st.floats(4.0, 50.0),
    Ku=st.sampled_from([90.0, -120.0, 200.0]),
    Kv=st.sampled_from([-95.0, 80.0]),
    u0=st.floats(0.0, 1000.0),
    v0=st.floats(0.0, 1000.0),
)


@SETTINGS
@given(
    cam=cameras,
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(1, 80),
    axis=st.sampled_from(["x", "y", "z", "Z"]),
    per_point=st.booleans(),
    psi_zero=st.booleans(),
)
@example(
    cam=paper.PaperCamera(0.0, 0.0, 0.0, (0.0, -800.0, 100.0), 16.0, 90.0, -95.0, 320.0, 240.0),
    seed=0, n=10, axis="z", per_point=False, psi_zero=False,
)  # fmt: skip
def test_c_backproject_equals_readable(cam, seed, n, axis, per_point, psi_zero):
    rng = np.random.default_rng(seed)
    uv = rng.uniform(-2000.0, 3000.0, (n, 2))
    value = rng.uniform(-500.0, 500.0, n) if per_point else float(rng.uniform(-500.0, 500.0))
    X, ok = assert_same(paper.backproject, cam, uv, axis, value, "corrected", psi_zero)
    if ok.any():
        k = "xyz".index(axis.lower())
        np.testing.assert_array_equal(X[ok, k], np.broadcast_to(value, n)[ok])


@pytest.mark.parametrize("axis", ["x", "y", "z"])
@pytest.mark.parametrize("psi_zero", [False, True])
def test_c_backproject_every_axis_and_psi_zero_like_readable(axis, psi_zero):
    rng = np.random.default_rng(6)
    for cam, uv, value in _cases(rng, 20):
        assert_same(paper.backproject, cam, uv, axis, value, "corrected", psi_zero)
        assert_same(
            paper.backproject, cam, uv, axis, np.full(len(uv), value), "corrected", psi_zero
        )


def _cases(rng, count):
    """Random fixed cameras looking near the base origin, pixels also outside the image."""
    for _ in range(count):
        eye = (*rng.uniform(-500.0, 500.0, 2), rng.uniform(100.0, 900.0))
        target = tuple(rng.uniform(-100.0, 100.0, 3))
        cam = scenes.fixed_camera(eye, target, scenes.FIXED_INTRINSICS, roll=rng.uniform(-1, 1))
        uv = rng.uniform(-2000.0, 3000.0, (int(rng.integers(1, 50)), 2))
        yield cam, uv, float(rng.uniform(-300.0, 300.0))


def test_c_backproject_failure_cases_like_readable():
    # a horizontal camera: pixels on and near the horizon of z = value are parallel rays
    cam = paper.PaperCamera(0.0, 0.0, 0.0, (0.0, -800.0, 100.0), 16.0, 90.0, -95.0, 320.0, 240.0)
    dv = np.concatenate([np.linspace(-1e-6, 1e-6, 21), [0.0, 1e-9, -1e-11], [-50.0, 50.0]])
    uv = np.column_stack([np.linspace(0.0, 640.0, dv.size), 240.0 + dv])
    X, ok = assert_same(paper.backproject, cam, uv, "z", 0.0, "corrected")
    assert 0 < ok.sum() < len(uv)
    assert "ray parallel to the known plane z" in _message(
        compiled, paper.backproject, cam, uv, "z", 0.0, "corrected"
    )
    # the plane through the lens (t = 0) and a plane above a camera that looks down: behind
    X, ok = assert_same(paper.backproject, cam, uv, "z", 100.0, "corrected")
    assert not ok.any()
    down = scenes.fixed_camera((0.0, -800.0, 600.0), (0.0, 0.0, 0.0), scenes.FIXED_INTRINSICS)
    uv2 = np.array([[down.u0, down.v0], [10.0, 10.0]])
    X, ok = assert_same(paper.backproject, down, uv2, "z", 2000.0, "corrected")
    assert not ok.any()
    assert "lies behind the camera" in _message(
        compiled, paper.backproject, down, uv2, "z", 2000.0, "corrected"
    )
    # overflow: the camera chain (1 / Ku) or the cut beyond float64's range
    tiny = paper.PaperCamera(0.1, -0.5, 0.2, (0.0, -800.0, 600.0), 16.0, 1e-306, -95.0, 1.0, 2.0)
    X, ok = assert_same(paper.backproject, tiny, uv2 * 1e5, "z", 0.0, "corrected")
    assert not ok.all()
    X, ok = assert_same(paper.backproject, down, uv2, "z", -1.7e308, "corrected")
    assert not ok.all()
    assert compiled(paper.backproject, down, np.zeros((0, 2)), "z", 0.0, "corrected").shape == (
        0,
        3,
    )


@pytest.mark.parametrize(
    ("uv_bad", "value", "message"),
    [
        (np.nan, 0.0, "uv: contains 1 NaN or infinite value(s)"),
        (None, np.inf, "value: contains 3 NaN or infinite value(s)"),
        (None, np.array([0.0, np.nan, 1.0]), "value: contains 1 NaN or infinite value(s)"),
        (None, np.zeros(4), "value: expected a scalar or shape (3,), got (4,)"),
        (None, np.zeros((3, 1)), "value: expected a scalar or shape (3,), got (3, 1)"),
    ],
)
def test_c_backproject_bad_input_keeps_the_message(uv_bad, value, message):
    cam = scenes.fixed_camera((0.0, -800.0, 600.0), (0.0, 0.0, 0.0), scenes.FIXED_INTRINSICS)
    uv = np.array([[300.0, 200.0], [640.0, 480.0], [10.0, 900.0]])
    if uv_bad is not None:
        uv[1, 0] = uv_bad
    for path in (compiled, readable):
        assert _message(path, paper.backproject, cam, uv, "z", value, "corrected") == message


def test_c_backproject_value_types():
    # ints, bools, float32 and 0-d arrays take the checked path, and give the float's result
    cam = scenes.fixed_camera((0.0, -800.0, 600.0), (0.0, 0.0, 0.0), scenes.FIXED_INTRINSICS)
    uv = np.array([[300.0, 200.0], [640.0, 480.0], [10.0, 900.0]])
    want = compiled(paper.backproject, cam, uv, "z", 3.0, "corrected")
    for value in (3, np.float32(3.0), np.array(3.0), np.float64(3.0)):
        got = compiled(paper.backproject, cam, uv, "z", value, "corrected")
        _assert_close(got, want)
    assert _message(compiled, paper.backproject, cam, uv, "w", 3.0, "corrected") == (
        "axis: expected one of 'x', 'y', 'z', got 'w'"
    )


# --- the DLT, eq. (3-1) ----------------------------------------------------------------------


@SETTINGS
@given(
    seed=st.integers(0, 2**32 - 1),
    trials=st.integers(1, 4),
    n=st.integers(6, 40),
    sigma=st.sampled_from([0.0, 0.5, 2.0]),
    depth=st.sampled_from([1000.0, 5.0, 0.0, 1e-9]),
    scale=st.sampled_from([1.0, 1e-3, 1e3]),
)
@example(seed=0, trials=1, n=6, sigma=0.0, depth=1000.0, scale=1.0)
def test_c_dlt_equals_readable(seed, trials, n, sigma, depth, scale):
    rng = np.random.default_rng(seed)
    d = bench.dlt_scene(trials, rng, n)
    cam = scenes.fixed_camera((0.0, -800.0, 600.0), (0.0, 0.0, 0.0), scenes.FIXED_INTRINSICS)
    world = scale * (d["points"] - (cam.lens_array + depth * scenes.optical_axis(cam)))
    uv = d["uv"] + rng.normal(0.0, sigma, d["uv"].shape)
    assert_same(paper.dlt_calibrate, world, uv)
    assert_same(paper.dlt_calibrate, world[0], uv[0])


def test_c_dlt_failure_cases_like_readable():
    rng = np.random.default_rng(7)
    d = bench.dlt_scene(6, rng, 12)
    cam = scenes.fixed_camera((0.0, -800.0, 600.0), (0.0, 0.0, 0.0), scenes.FIXED_INTRINSICS)
    points, uv = d["points"].copy(), d["uv"] + rng.normal(0.0, 0.3, d["uv"].shape)
    points[1, :, 2] = 7.0  # coplanar
    points[2] = np.outer(np.linspace(-1.0, 1.0, 12), [30.0, 20.0, 10.0])  # collinear
    points[3] = points[3] - cam.lens_array  # the origin at the lens, exact pixels: a34 = 0 fits,
    uv[3] = d["uv"][3]  # so [A | b] has a null vector with a34 = 0 and A is rank deficient
    near = cam.lens_array + 1e-9 * scenes.optical_axis(cam)
    points[4] = points[4] - near  # the origin on the principal plane (exact pixels)
    uv[4] = d["uv"][4]
    P, ok = assert_same(paper.dlt_calibrate, points, uv)
    assert ok.tolist() == [True, False, False, False, False, True]
    masks = [compiled(fixed.dlt_calibrate, points[t], uv[t], errors="mask")[1] for t in range(6)]
    assert [bool(m) for m in masks] == ok.tolist()
    for t, text in ((1, "coplanar"), (2, "coplanar"), (3, "rank deficient"), (4, "principal")):
        assert text in _message(compiled, paper.dlt_calibrate, points[t], uv[t])
        assert _message(compiled, paper.dlt_calibrate, points[t], uv[t]) == _message(
            readable, paper.dlt_calibrate, points[t], uv[t]
        )
    # the message names the first failing batch items, as on the numpy path
    assert "(batch items [1, 2])" in _message(compiled, paper.dlt_calibrate, points, uv)
    # overflow: coordinates whose products leave float64's range (the C kernel declines them:
    # its QR is unscaled; the numpy path gives the failure)
    huge = d["points"][0] * 1e200
    assert_same(paper.dlt_calibrate, huge, d["uv"][0])
    code = np.empty(1, np.uint8)
    tols = (fixed.COPLANAR_TOL, fixed.ORIGIN_DEPTH_TOL, fixed.RANK_TOL)
    status = _small.dlt(huge, d["uv"][0], np.empty((3, 4)), code, *tols)
    assert status == _small.UNSUITABLE


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (
            lambda p, u: (p[:5], u[:5]),
            "dlt_calibrate: the 11 parameters need at least 6 points, got 5",
        ),
        (lambda p, u: (np.where(p > 50, np.nan, p), u), "points: contains"),
        (lambda p, u: (p, np.where(u > 500, np.inf, u)), "uv: contains"),
        (lambda p, u: (p, u[:-1]), "points and uv: row counts differ, (12,) against (11,)"),
        (lambda p, u: (p[:, :2], u), "points: expected shape (..., N, 3), got (12, 2)"),
    ],
)
def test_c_dlt_bad_input_keeps_the_message(change, message):
    d = bench.dlt_scene(1, np.random.default_rng(8), 12)
    points, uv = change(d["points"][0], d["uv"][0])
    for path in (compiled, readable):
        assert _message(path, paper.dlt_calibrate, points, uv).startswith(message)
    assert _message(compiled, paper.dlt_calibrate, points, uv) == _message(
        readable, paper.dlt_calibrate, points, uv
    )


def test_c_dlt_coplanarity_near_the_tolerance_like_svd():
    # the centred points' smallest over largest singular value around COPLANAR_TOL: the C
    # kernel's Jacobi singular values decide as LAPACK's do
    rng = np.random.default_rng(31)
    ratios = [1e-2, 1e-6, 3e-9, 1.001e-9, 0.999e-9, 5e-10, 1e-12, 0.0]
    X = []
    for r in ratios:
        G = rng.normal(size=(20, 3))
        U, _ = np.linalg.qr(G - G.mean(axis=0))
        V, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        X.append(U @ np.diag([100.0, 60.0, 100.0 * r]) @ V.T + rng.uniform(-20.0, 20.0, 3))
    X = np.stack(X)
    cam = scenes.fixed_camera((0.0, -800.0, 600.0), (0.0, 0.0, 0.0), scenes.FIXED_INTRINSICS)
    uv = scenes.true_pixels(cam, X.reshape(-1, 3)).reshape(len(ratios), 20, 2)
    uv = uv + rng.normal(0.0, 0.3, uv.shape)
    _, ok = compiled(paper.dlt_calibrate, X, uv, errors="mask")
    assert ok.tolist() == [True] * 4 + [False] * 4
    _, ok2 = readable(paper.dlt_calibrate, X, uv, errors="mask")
    np.testing.assert_array_equal(ok, ok2)


def test_c_dlt_batches_and_shapes():
    rng = np.random.default_rng(9)
    d = bench.dlt_scene(6, rng, 9)
    uv = d["uv"] + rng.normal(0.0, 0.3, d["uv"].shape)
    with on_path("c"):
        P = paper.dlt_calibrate(d["points"].reshape(2, 3, 9, 3), uv.reshape(2, 3, 9, 2))
        one = paper.dlt_calibrate(d["points"][4], uv[4])
        empty = paper.dlt_calibrate(np.zeros((0, 9, 3)), np.zeros((0, 9, 2)))
    assert P.shape == (2, 3, 3, 4) and one.shape == (3, 4) and empty.shape == (0, 3, 4)
    _assert_close(P.reshape(6, 3, 4)[4], one)
    _assert_close(P.reshape(6, 3, 4), readable(paper.dlt_calibrate, d["points"], uv))
    # more points than the C kernel's stack scratch (100)
    d = bench.dlt_scene(2, rng, 150)
    assert_same(paper.dlt_calibrate, d["points"], d["uv"] + rng.normal(0.0, 0.5, d["uv"].shape))


# --- extreme coordinates -----------------------------------------------------------------------

_extreme = st.one_of(
    st.floats(-1e3, 1e3),
    st.sampled_from([0.0, 1e-300, -1e-300, 1e300, -1e300, 5e-324, 1e200, -1e154, 1e-160]),
    st.floats(allow_nan=True, allow_infinity=True),
)


def _extreme_array(rows: int, cols: int):
    return hnp.arrays(np.float64, (rows, cols), elements=_extreme)


def _masks_or_message(path, fn, *args, **kwargs):
    try:
        return path(fn, *args, errors="mask", **kwargs)[1].tolist()
    except ValueError as exc:
        return str(exc)


def test_the_largest_float_is_finite_on_both_paths():
    # found by the test below: cv2.checkRange, the checked path's finiteness test of small
    # arrays, refused +DBL_MAX ("uv2: contains 0 NaN or infinite value(s)"); the C kernel takes it
    d = bench.stereo_scene(1, np.random.default_rng(10))
    uv2 = np.full((1, 2), np.finfo(float).max)
    for path in (compiled, readable):
        X, ok = path(paper.triangulate, d["P1"], d["P2"], d["uv1"], uv2, errors="mask")
        assert not ok.any() and np.isnan(X).all()


@SETTINGS
@given(data=st.data(), n=st.integers(0, 8), axis=st.sampled_from(["x", "y", "z"]))
def test_c_kernels_on_extreme_coordinates_like_readable(data, n, axis):
    # huge, tiny, subnormal and non-finite entries: the same failure masks (or the same
    # ValueError) on both paths; overflowing rows are failures, never silent garbage
    cam = paper.PaperCamera(0.3, -0.8, 0.1, (200.0, -300.0, 700.0), 16.0, 90.0, -95.0, 320.0, 240.0)
    P1 = paper.projection_matrix(cam)
    P2 = paper.projection_matrix(
        paper.PaperCamera(-0.2, -0.8, 0.0, (700.0, -300.0, 700.0), 16.0, 90.0, -95.0, 320.0, 240.0)
    )
    uv1, uv2 = data.draw(_extreme_array(n, 2)), data.draw(_extreme_array(n, 2))
    value = data.draw(st.sampled_from([0.0, 5.0, 1e300, -1e-300]))
    for fn, args in (
        (paper.triangulate, (P1, P2, uv1, uv2)),
        (paper.backproject, (cam, uv1, axis, value, "corrected")),
    ):
        assert _masks_or_message(compiled, fn, *args) == _masks_or_message(readable, fn, *args)
    m = data.draw(st.integers(6, 10))
    points, uv = data.draw(_extreme_array(m, 3)), data.draw(_extreme_array(m, 2))
    assert _masks_or_message(compiled, paper.dlt_calibrate, points, uv) == _masks_or_message(
        readable, paper.dlt_calibrate, points, uv
    )
