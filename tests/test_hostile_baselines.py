"""Hostile input to eyebench.baselines and eyebench.bounds: random shapes, dtypes (float32, int,
object), NaN, inf, empty arrays and huge or tiny coordinates, in the pattern of
tests/test_hostile_paper.py.

The property: every call either returns finite output of the right shape (with
``errors="mask"``: finite unflagged rows, NaN flagged rows) or raises a ValueError
(DegenerateGeometryError included) whose message is not empty. The two optimisers
(:func:`dlt_gold_standard`, :func:`calibrate_opencv`) may also raise their documented
non-convergence RuntimeError, which must name the function. Nothing else: no TypeError,
IndexError, cv2.error, LinAlgError, OverflowError, no RuntimeWarning.
"""

from datetime import timedelta

import cv2
import numpy as np
import pytest
from _hostile import arrays, elements, hostile_or
from hypothesis import HealthCheck, event, example, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from eyebench import baselines, bounds, paper

CAM1 = paper.PaperCamera(0.3, -0.8, 0.1, (200.0, -300.0, 700.0), 16.0, 90.0, -95.0, 320.0, 240.0)
CAM2 = paper.PaperCamera(-0.2, -0.8, 0.0, (700.0, -300.0, 700.0), 16.0, 90.0, -95.0, 320.0, 240.0)
P1 = paper.projection_matrix(CAM1)
P2 = paper.projection_matrix(CAM2)
K1, CAM2BASE_CV1 = paper.opencv_from_paper(CAM1)


CENTRE = np.array([450.0, 400.0, 0.0])  # in front of both cameras
good_points = (
    st.integers(6, 15)
    .flatmap(
        lambda n: hnp.arrays(
            np.float64, (n, 3), elements=st.floats(-150.0, 150.0), fill=st.nothing()
        )
    )
    .map(lambda offsets: CENTRE + offsets)
)


def scene_points(max_rows: int = 12):
    """Points in front of both cameras (exercises the success path) or a hostile array."""
    return hostile_or(good_points, arrays(3, max_rows))


def pixels_of(P, X, noise=0.0):
    with np.errstate(all="ignore"):  # huge P: non-finite pixels are part of the hostile input
        x = np.c_[X, np.ones(len(X))] @ P.T
        return x[:, :2] / x[:, 2:] + noise


noises = st.sampled_from([0.0, 0.0, 0.5, 1e6])


@st.composite
def point_pixel_pairs(draw):
    """(points, uv): exact or noisy pixels of good points, or one or both hostile."""
    kind = draw(st.sampled_from(["good", "good", "good", "bad points", "bad uv", "both"]))
    X = draw(good_points) if kind in ("good", "bad uv") else draw(arrays(3))
    if kind in ("good", "bad points") and usable(X):
        return X, pixels_of(P1, X, draw(noises))
    return X, draw(arrays(2))


def _varied(good: np.ndarray):
    """Equivalent variants of a good matrix, so that Hypothesis does not run it only once.

    A projection matrix at any non-zero scale is the same camera; a camera matrix gets other
    focal lengths; a pose another translation.
    """
    if good.shape == (3, 4):
        scale = st.one_of(st.floats(0.1, 10.0), st.sampled_from([-1.0, -3.0, 1e-8, 1e8]))
        return scale.map(lambda c: c * good)
    if good.shape == (3, 3):
        return st.tuples(st.floats(100.0, 5000.0), st.floats(100.0, 5000.0)).map(
            lambda f: good * np.array([[f[0] / good[0, 0]], [f[1] / good[1, 1]], [1.0]])
        )
    shift = hnp.arrays(np.float64, 3, elements=st.floats(-100.0, 100.0))
    return shift.map(lambda d: good + np.pad(d[:, None], ((0, 1), (3, 0))))


def matrices(good: np.ndarray):
    """A good matrix (varied, see _varied) most of the time, else a hostile one of any shape."""
    return hostile_or(
        _varied(good),
        st.one_of(
            hnp.arrays(np.float64, good.shape, elements=elements),
            hnp.arrays(
                np.float64, hnp.array_shapes(min_dims=0, max_dims=3, max_side=5), elements=elements
            ),
            st.sampled_from([None, "P", np.zeros(good.shape), np.full(good.shape, np.nan)]),
        ),
    )


scalars = hostile_or(
    st.floats(0.01, 10.0),
    st.one_of(
        elements, st.integers(-5, 5), st.sampled_from([None, "1", True, np.float32(1.0), 1 + 2j])
    ),
)


def usable(points) -> bool:
    """Finite float (N, 3) points, N >= 1, that can be projected to make matching pixels."""
    return (
        points.dtype == float
        and points.ndim == 2
        and points.shape[0] > 0
        and points.shape[1] == 3
        and bool(np.all(np.isfinite(points)))
    )


def rows(a):
    return a.shape[0] if getattr(a, "ndim", 0) == 2 else None


def call(fn, *args, expect_shape=None, optimiser=False, **kwargs):
    """Apply the property to one call; return the (unmasked) output or None if it raised."""
    try:
        out = fn(*args, **kwargs)
    except ValueError as exc:  # DegenerateGeometryError is a ValueError
        assert str(exc), "an error must say what is wrong"
        return None
    except RuntimeError as exc:
        if not optimiser:
            raise
        assert fn.__name__ in str(exc), f"a non-convergence error must name {fn.__name__}"
        return None
    if (
        isinstance(out, tuple)
        and len(out) == 2
        and getattr(out[1], "dtype", None) == np.dtype(bool)
    ):
        out, ok = out  # errors="mask": flagged rows NaN, the others finite
        assert ok.shape == out.shape[:1]
        assert np.all(np.isfinite(out[ok]))
        assert np.all(np.isnan(out[~ok]))
    else:
        assert np.all(np.isfinite(out)), "unflagged output must be finite"
    if expect_shape is not None:
        assert out.shape == expect_shape
    event(f"{fn.__name__} returned")
    return out


# numpy's floating-point warnings are failures here wherever numpy raises them (pyproject's
# filter only covers warnings attributed to eyebench's own modules)
pytestmark = pytest.mark.filterwarnings("error::RuntimeWarning")

SETTINGS = settings(
    max_examples=120,
    deadline=timedelta(seconds=10),  # a call that takes this long on a dozen points has hung
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
ERRORS = st.sampled_from(["raise", "mask", "bogus"])


# ---- calibration -----------------------------------------------------------------------------


@SETTINGS
@given(pair=point_pixel_pairs())
def test_dlt_normalized_hostile(pair):
    P = call(baselines.dlt_normalized, *pair, expect_shape=(3, 4))
    if P is not None:
        assert P[2, 3] == 1.0 or np.isclose(np.linalg.norm(P), 1.0)


@settings(SETTINGS, max_examples=60)
@given(pair=point_pixel_pairs(), max_nfev=st.sampled_from([1, 5, 200]))
def test_dlt_gold_standard_hostile(pair, max_nfev):
    call(baselines.dlt_gold_standard, *pair, max_nfev=max_nfev, expect_shape=(3, 4), optimiser=True)


@SETTINGS
@given(P=matrices(P1))
# found by this test: blocks with exact zeros, on which cv2's RQ put a 0 on K's diagonal
@example(P=np.array([[0.0, 0.0, 1.0, 4.5e15], [1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]]))
@example(P=np.array([[0.0, 1.0, 1.0, 4.5e15], [1.0, 1.0, 1.0, 1.0], [1.0, 0.0, 1.0, 1.0]]))
def test_decompose_projection_hostile(P):
    try:
        K, R, t = baselines.decompose_projection(P)
    except ValueError as exc:
        assert str(exc)
        return
    event("decompose_projection returned")
    assert K.shape == (3, 3) and R.shape == (3, 3) and t.shape == (3,)
    assert np.all(np.isfinite(K)) and np.all(np.isfinite(R)) and np.all(np.isfinite(t))
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-9)


@SETTINGS
@given(
    K=matrices(K1),
    rvec=hostile_or(hnp.arrays(np.float64, 3, elements=st.floats(-3.0, 3.0)), arrays(3, 1)),
    tvec=hostile_or(hnp.arrays(np.float64, 3, elements=st.floats(-1e3, 1e3)), arrays(3, 1)),
)
def test_projection_from_calibration_hostile(K, rvec, tvec):
    call(baselines.projection_from_calibration, K, rvec, tvec, expect_shape=(3, 4))


@SETTINGS
@given(P=matrices(P1), pair=point_pixel_pairs(), errors=ERRORS)
def test_reprojection_error_hostile(P, pair, errors):
    points, uv = pair
    call(
        baselines.reprojection_error,
        P,
        points,
        uv,
        errors=errors,
        expect_shape=(rows(points),) if rows(points) is not None else None,
    )


BOARD = np.array([[x, y, 0.0] for x in range(0, 200, 25) for y in range(0, 150, 25)])


def board_views(n_views: int, seed: int = 7) -> list[np.ndarray]:
    """Exact pixels of ``n_views`` tilted views of BOARD seen by the camera K1."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n_views):
        rvec = rng.normal(0.0, 0.3, 3)
        tvec = np.array([-100.0, -75.0, 600.0]) + rng.normal(0.0, 20.0, 3)
        out.append(cv2.projectPoints(BOARD, rvec, tvec, K1, None)[0][:, 0, :])
    return out


BOARD_VIEWS = board_views(3)


@st.composite
def views(draw, last: int):
    """Three board views (good), a list of 0..3 hostile views, one bare array, or junk."""
    kind = draw(st.sampled_from(["good", "good", "list", "array", "junk"]))
    if kind == "good":
        good = [BOARD] * 3 if last == 3 else BOARD_VIEWS
        return [v + draw(noises) * (last == 2) for v in good]
    if kind == "junk":
        return draw(st.sampled_from([None, "abc", 3.0, [[1.0, 2.0]], []]))
    if kind == "array":
        return draw(arrays(last))
    return draw(st.lists(arrays(last), min_size=0, max_size=3))


@settings(SETTINGS, max_examples=80)
@given(
    objs=views(3),
    imgs=views(2),
    image_size=st.one_of(
        st.just((640, 480)),
        st.tuples(elements, elements),
        st.sampled_from([None, "ab", (640,), (0, 480), (-1, 5), (640, 480, 3), 640]),
    ),
    distortion=st.sampled_from(["none", "k1k2", "k1k2p1p2k3", "radial"]),
    errors=ERRORS,
    gn_tol=st.sampled_from([1e-4, 0.0, -1.0, float("nan")]),
)
def test_calibrate_opencv_hostile(objs, imgs, image_size, distortion, errors, gn_tol):
    try:
        out = baselines.calibrate_opencv(
            objs, imgs, image_size, distortion, max_iter=30, gn_tol=gn_tol, errors=errors
        )
    except ValueError as exc:
        assert str(exc)
        return
    except RuntimeError as exc:
        assert "calibrate_opencv" in str(exc)
        return
    res, ok = out if isinstance(out, tuple) else (out, True)
    event(f"calibrate_opencv returned ok={ok}")
    fields = [res.K, res.dist, res.rvecs, res.tvecs, res.rms]
    if ok:
        assert all(np.all(np.isfinite(f)) for f in fields) and res.converged
        assert res.K.shape == (3, 3) and res.dist.shape == (5,)
    else:
        assert all(np.all(np.isnan(f)) for f in fields) and not res.converged


def test_calibrate_opencv_succeeds_on_a_planar_board():
    """The success path of the hostile test above: exact pixels of three tilted board views."""
    res = baselines.calibrate_opencv([BOARD] * 3, BOARD_VIEWS, (640, 480), "none")
    np.testing.assert_allclose(res.K, K1, rtol=1e-6, atol=1e-4)
    assert res.rms < 1e-6


# ---- triangulation -----------------------------------------------------------------------------

TRIANGULATORS = [
    baselines.triangulate_opencv,
    baselines.triangulate_midpoint,
    baselines.triangulate_optimal,
]


@st.composite
def pixel_pairs(draw):
    """Matching pixels of scene points (success path), or one or two hostile arrays."""
    kind = draw(st.sampled_from(["good", "good", "good", "bad uv1", "bad uv2", "both"]))
    X = draw(good_points)
    noise = draw(noises)
    uv1 = pixels_of(P1, X, noise) if kind in ("good", "bad uv2") else draw(arrays(2))
    uv2 = pixels_of(P2, X, -noise) if kind in ("good", "bad uv1") else draw(arrays(2))
    return uv1, uv2


@pytest.mark.parametrize("fn", TRIANGULATORS, ids=lambda f: f.__name__)
@SETTINGS
@given(Pa=matrices(P1), Pb=matrices(P2), pair=pixel_pairs(), errors=ERRORS)
def test_triangulators_hostile(fn, Pa, Pb, pair, errors):
    uv1, uv2 = pair
    call(
        fn,
        Pa,
        Pb,
        uv1,
        uv2,
        errors=errors,
        expect_shape=(rows(uv1), 3) if rows(uv1) is not None else None,
    )


@SETTINGS
@given(Pa=matrices(P1), Pb=matrices(P2))
def test_fundamental_from_projections_hostile(Pa, Pb):
    F = call(baselines.fundamental_from_projections, Pa, Pb, expect_shape=(3, 3))
    if F is not None:
        assert np.isclose(np.linalg.norm(F), 1.0)


@pytest.mark.parametrize("fn", TRIANGULATORS, ids=lambda f: f.__name__)
def test_triangulators_recover_scene_points(fn):
    """The success path of the hostile tests: exact pixels give the points back."""
    rng = np.random.default_rng(3)
    X = np.array([450.0, 400.0, 0.0]) + rng.uniform(-150, 150, (20, 3))
    uv1 = paper.project(CAM1, X)
    uv2 = paper.project(CAM2, X)
    np.testing.assert_allclose(fn(P1, P2, uv1, uv2), X, atol=1e-6)


# ---- one image, one known coordinate -----------------------------------------------------------


@SETTINGS
@given(
    K=matrices(K1),
    dist=st.one_of(
        st.none(),
        st.just(np.zeros(5)),
        st.just(np.array([-0.2, 0.05, 0.0, 0.0, 0.0])),
        hnp.arrays(
            np.float64, st.sampled_from([(0,), (3,), (4,), (5,), (8,), (2, 2)]), elements=elements
        ),
    ),
    T=matrices(CAM2BASE_CV1),
    uv=hostile_or(good_points.map(lambda X: pixels_of(P1, X)), arrays(2)),
    axis=hostile_or(st.sampled_from(["x", "y", "z"]), st.sampled_from(["w", 2, None])),
    value=hostile_or(
        st.floats(-100.0, 100.0), st.one_of(elements, st.just(np.zeros(3)), st.just("0"))
    ),
    errors=ERRORS,
)
def test_backproject_opencv_hostile(K, dist, T, uv, axis, value, errors):
    call(
        baselines.backproject_opencv,
        K,
        dist,
        T,
        uv,
        axis,
        value,
        errors=errors,
        expect_shape=(rows(uv), 3) if rows(uv) is not None else None,
    )


# ---- bounds -------------------------------------------------------------------------------------


@SETTINGS
@given(P=matrices(P1), X=scene_points())
def test_jacobians_hostile(P, X):
    n = rows(X)
    call(bounds.jacobian_point, P, X, expect_shape=(n, 2, 3) if n is not None else None)
    call(bounds.jacobian_dlt, P, X, expect_shape=(n, 2, 11) if n is not None else None)


@SETTINGS
@given(Pa=matrices(P1), Pb=matrices(P2), X=scene_points(), sigma=scalars, errors=ERRORS)
def test_crlb_triangulation_hostile(Pa, Pb, X, sigma, errors):
    n = rows(X)
    call(
        bounds.crlb_triangulation,
        Pa,
        Pb,
        X,
        sigma,
        errors=errors,
        expect_shape=(n, 3, 3) if n is not None else None,
    )


@SETTINGS
@given(
    P=matrices(P1),
    X=scene_points(),
    axis=st.sampled_from(["x", "y", "z", "q", 0]),
    sigma=scalars,
    errors=ERRORS,
)
def test_crlb_backprojection_hostile(P, X, axis, sigma, errors):
    n = rows(X)
    call(
        bounds.crlb_backprojection,
        P,
        X,
        axis,
        sigma,
        errors=errors,
        expect_shape=(n, 3, 3) if n is not None else None,
    )


@SETTINGS
@given(
    P=matrices(P1),
    cal=scene_points(),
    test=scene_points(),
    axis=st.sampled_from(["x", "y", "z", "q"]),
    sigma=scalars,
)
def test_crlb_dlt_family_hostile(P, cal, test, axis, sigma):
    call(bounds.crlb_dlt, P, cal, sigma, expect_shape=(11, 11))
    out = call(bounds.crlb_dlt_reprojection, P, cal, test, sigma)
    if out is not None:
        assert isinstance(out, float)
    m = rows(test)
    call(
        bounds.crlb_dlt_location,
        P,
        cal,
        test,
        axis,
        sigma,
        expect_shape=(m, 3, 3) if m is not None else None,
    )


@SETTINGS
@given(
    rmse=st.one_of(
        st.floats(0.0, 10.0), elements, arrays(1).map(np.ravel), st.just("a"), st.none()
    ),
    cov=st.one_of(
        st.just(np.eye(3)),
        hnp.arrays(
            np.float64, hnp.array_shapes(min_dims=0, max_dims=3, max_side=4), elements=elements
        ),
        st.just(np.eye(3)),
        st.just(np.stack([np.eye(3)] * 4)),
        st.just(np.zeros((0, 3, 3))),
        st.just(np.array([[None]], dtype=object)),
    ),
)
def test_efficiency_hostile(rmse, cov):
    call(bounds.efficiency, rmse, cov)
