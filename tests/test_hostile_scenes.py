"""Hostile input to eyebench.scenes: random shapes, dtypes (float32, int, object), NaN, inf,
empty arrays, wrong types and huge or tiny values, in the pattern of tests/test_hostile_paper.py.

The property: every call either returns finite output of the documented shape (a PaperCamera
with a finite pose) or raises a ValueError (DegenerateGeometryError included) with a message.
The inverse kinematics may also raise its documented RuntimeError ("ik: no convergence ...").
Nothing else: no TypeError, IndexError, cv2.error, LinAlgError, MemoryError, RuntimeWarning.
"""

from datetime import timedelta

import numpy as np
import pytest
from _hostile import elements, hostile_or, junk
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from eyebench import paper, scenes


def any_array():
    return st.one_of(
        hnp.arrays(
            np.float64, hnp.array_shapes(min_dims=0, max_dims=3, max_side=5), elements=elements
        ),
        hnp.arrays(
            np.int64,
            hnp.array_shapes(min_dims=1, max_dims=2, max_side=4),
            elements=st.integers(-(2**62), 2**62),
        ),
        hnp.arrays(
            np.float32,
            hnp.array_shapes(min_dims=1, max_dims=2, max_side=4),
            elements=st.floats(-1e4, 1e4, width=32),
        ),
        st.just(np.zeros((0, 3))),
        st.just(np.array([[None] * 3], dtype=object)),
        junk,
    )


def vec(n: int, lo: float = -1e3, hi: float = 1e3):
    """A good (n,) float vector, or a hostile array or object."""
    return hostile_or(
        hnp.arrays(np.float64, n, elements=st.floats(lo, hi), fill=st.nothing()), any_array()
    )


def points(lo=-500.0, hi=500.0):
    good = st.integers(0, 12).flatmap(
        lambda n: hnp.arrays(np.float64, (n, 3), elements=st.floats(lo, hi), fill=st.nothing())
    )
    return hostile_or(good, any_array())


def scalar(lo=-1e3, hi=1e3):
    return hostile_or(
        st.floats(lo, hi),
        st.one_of(
            elements,
            st.integers(-5, 5),
            st.sampled_from([None, "1", True, np.float32(1.0), 1 + 2j]),
        ),
    )


def count(lo=2, hi=30):
    """Counts: good ints, or zero, negative, non-integral, bool, str or float."""
    return hostile_or(
        st.integers(lo, hi),
        st.sampled_from([0, -1, 1, 2.5, 3.0, True, "3", None, np.int64(4), float("nan")]),
    )


def rng_or_junk():
    return hostile_or(
        st.integers(0, 2**32).map(np.random.default_rng), st.sampled_from([None, 0, "rng"])
    )


INTR = scenes.FIXED_INTRINSICS
HAND = scenes.HAND_INTRINSICS
CAM = scenes.fixed_camera([0.0, -900.0, 600.0], [0.0, 0.0, 0.0], INTR)
cameras = hostile_or(
    st.sampled_from([CAM, scenes.fixed_camera([300.0, -800.0, 900.0], [0.0, 0.0, 0.0], INTR, 0.3)]),
    st.sampled_from([None, "cam", np.eye(4), INTR]),
)
intrinsics = hostile_or(
    st.sampled_from([INTR, HAND]), st.sampled_from([None, "intr", CAM, np.eye(3)])
)
pose_T = hostile_or(
    st.tuples(vec(3), vec(3))
    .filter(lambda t: all(isinstance(x, np.ndarray) and x.shape == (3,) for x in t))
    .map(lambda t: _safe_look_at(*t)),
    any_array(),
)


def _safe_look_at(eye, target):
    try:
        return scenes.look_at(eye, target)
    except ValueError:
        return np.eye(4)


# numpy's floating-point warnings are failures here wherever numpy raises them (pyproject's
# filter only covers warnings attributed to eyebench's own modules)
pytestmark = pytest.mark.filterwarnings("error::RuntimeWarning")

SETTINGS = settings(
    max_examples=100,
    deadline=timedelta(seconds=10),  # a scene function that takes this long has hung
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)


def finite_camera(cam) -> bool:
    return isinstance(cam, paper.PaperCamera) and bool(np.all(np.isfinite(cam.cam2base)))


def call(fn, *args, shape=None, ik=False, **kwargs):
    """Apply the property; return the output or None if the call raised a ValueError."""
    try:
        out = fn(*args, **kwargs)
    except ValueError as exc:  # DegenerateGeometryError is a ValueError
        assert str(exc), "an error must say what is wrong"
        return None
    except RuntimeError as exc:
        if not ik:
            raise
        assert str(exc).startswith("ik: no convergence"), str(exc)
        return None
    items = out if isinstance(out, tuple | list) else [out]
    for item in items:
        if isinstance(item, paper.PaperCamera):
            assert finite_camera(item), "a camera must have a finite pose"
        elif isinstance(item, np.ndarray) and item.dtype != bool:
            assert np.all(np.isfinite(item)), "output must be finite"
    if shape is not None:
        assert np.shape(out) == shape, (np.shape(out), shape)
    event(f"{getattr(fn, '__name__', fn)} returned")
    return out


def n_rows(a):
    return a.shape[0] if isinstance(a, np.ndarray) and a.ndim == 2 and a.shape[1] == 3 else None


# ---- cameras -------------------------------------------------------------------------------------


@SETTINGS
@given(
    vals=st.tuples(
        scalar(1.0, 100.0),
        scalar(-300, 300),
        scalar(-300, 300),
        scalar(),
        scalar(),
        count(1, 4000),
        count(1, 4000),
    )
)
def test_intrinsics_hostile(vals):
    intr = call(scenes.Intrinsics, *vals)
    if intr is not None:
        assert np.all(np.isfinite(intr.K)) and np.linalg.det(intr.K) != 0
        assert intr.width >= 1 and intr.height >= 1


@SETTINGS
@given(eye=vec(3), target=vec(3), roll=scalar(-4.0, 4.0))
def test_look_at_hostile(eye, target, roll):
    T = call(scenes.look_at, eye, target, roll, shape=(4, 4))
    if T is not None:
        np.testing.assert_allclose(T[:3, :3].T @ T[:3, :3], np.eye(3), atol=1e-9)


@SETTINGS
@given(T=pose_T, intr=intrinsics)
def test_camera_from_pose_hostile(T, intr):
    call(scenes.camera_from_pose, T, intr)


@SETTINGS
@given(eye=vec(3), target=vec(3), intr=intrinsics, roll=scalar(-4.0, 4.0))
def test_fixed_camera_hostile(eye, target, intr, roll):
    call(scenes.fixed_camera, eye, target, intr, roll)


@SETTINGS
@given(cam=cameras)
def test_optical_axis_hostile(cam):
    call(scenes.optical_axis, cam, shape=(3,))


@SETTINGS
@given(
    baseline=scalar(1.0, 1e3),
    convergence=hostile_or(st.floats(0.0, 3.0), st.one_of(st.none(), elements)),
    distance=scalar(1.0, 3e3),
    intr=intrinsics,
    center=vec(3),
    direction=vec(3),
)
def test_stereo_rig_hostile(baseline, convergence, distance, intr, center, direction):
    call(scenes.stereo_rig, baseline, convergence, distance, intr, center, direction=direction)


@SETTINGS
@given(cam=cameras, X=points())
def test_camera_points_hostile(cam, X):
    n = n_rows(X)
    call(scenes.camera_points, cam, X, shape=(n, 3) if n is not None else None)


# Distortion vectors of a size OpenCV accepts (4, 5, 8, 12, 14), or hostile ones.
dist_vectors = hostile_or(
    st.one_of(
        st.none(),
        st.just(np.zeros(5)),
        st.just([-0.2, 0.05, 0.0, 0.0]),
        hnp.arrays(np.float64, st.sampled_from([4, 5, 8, 12, 14]), elements=st.floats(-1.0, 1.0)),
    ),
    any_array(),
)


@SETTINGS
@given(cam=cameras, X=points(), dist=dist_vectors)
def test_true_pixels_hostile(cam, X, dist):
    n = n_rows(X)
    call(scenes.true_pixels, cam, X, dist, shape=(n, 2) if n is not None else None)


@SETTINGS
@given(cam=cameras, X=points(), intr=intrinsics, margin=scalar(0.0, 50.0))
def test_in_view_hostile(cam, X, intr, margin):
    n = n_rows(X)
    ok = call(scenes.in_view, cam, X, intr, margin, shape=(n,) if n is not None else None)
    if ok is not None:
        assert ok.dtype == bool


# ---- robot ---------------------------------------------------------------------------------------

Q_GOOD = hnp.arrays(np.float64, 6, elements=st.floats(-3.0, 3.0))
joint_angles = hostile_or(Q_GOOD, any_array())
robots = hostile_or(st.just(scenes.PUMA560), st.sampled_from([None, "PUMA", np.eye(4)]))


@SETTINGS
@given(
    dh=hostile_or(
        hnp.arrays(
            np.float64, st.tuples(st.integers(1, 7), st.just(4)), elements=st.floats(-500.0, 500.0)
        ),
        any_array(),
    ),
    qlim=st.one_of(st.none(), any_array(), st.just(np.array([[-1.0, 1.0]] * 6))),
)
def test_dhrobot_hostile(dh, qlim):
    robot = call(scenes.DHRobot, dh, qlim)
    if robot is not None:
        call(robot.fk, np.zeros(robot.n), shape=(4, 4))


@SETTINGS
@given(
    q=hostile_or(
        hnp.arrays(
            np.float64, st.sampled_from([(6,), (3, 6), (2, 2, 6)]), elements=st.floats(-10.0, 10.0)
        ),
        any_array(),
    )
)
def test_fk_and_friends_hostile(q):
    shape = q.shape if isinstance(q, np.ndarray) else None
    T = call(scenes.PUMA560.fk, q)
    if T is not None:
        assert T.shape == (*shape[:-1], 4, 4)
    call(scenes.PUMA560.wrap_to_limits, q, shape=shape)
    call(scenes.PUMA560.within_limits, q)
    call(scenes.PUMA560.jacobian, q, shape=(6, 6) if shape == (6,) else None)


@settings(SETTINGS, max_examples=40)
@given(
    q=Q_GOOD,
    target=hostile_or(Q_GOOD.map(scenes.PUMA560.fk), any_array()),
    q0=joint_angles,
    restarts=hostile_or(st.integers(0, 2), st.sampled_from([-1, 9, None, 1.0, "1", True])),
    tol=scalar(1e-9, 1e-6),
)
def test_ik_hostile(q, target, q0, restarts, tol):
    q_hat = call(
        scenes.PUMA560.ik, target, q0, restarts=restarts, tol=tol, max_nfev=50, shape=(6,), ik=True
    )
    if q_hat is not None:
        np.testing.assert_allclose(scenes.PUMA560.fk(q_hat), target, atol=1e-6)


@SETTINGS
@given(
    robot=robots,
    q=joint_angles,
    cam2flange=hostile_or(st.just(scenes.CAM2FLANGE_DEFAULT), any_array()),
    intr=intrinsics,
)
def test_hand_camera_hostile(robot, q, cam2flange, intr):
    call(scenes.hand_camera, robot, q, cam2flange, intr)


@settings(SETTINGS, max_examples=30)
@given(robot=robots, T=pose_T, q0=joint_angles)
def test_place_hand_camera_hostile(robot, T, q0):
    call(
        scenes.place_hand_camera,
        robot,
        T,
        scenes.CAM2FLANGE_DEFAULT,
        q0,
        restarts=0,
        max_nfev=30,
        shape=(6,),
        ik=True,
    )


# ---- work-pieces -------------------------------------------------------------------------------


@SETTINGS
@given(start=vec(3), end=vec(3), n=count())
def test_seam_line_hostile(start, end, n):
    call(scenes.seam_line, start, end, n, shape=(n, 3) if isinstance(n, int) else None)


@SETTINGS
@given(
    center=vec(2),
    radius=scalar(0.1, 1e3),
    a0=scalar(-7.0, 7.0),
    a1=scalar(-7.0, 7.0),
    n=count(),
    height=scalar(),
)
def test_seam_arc_hostile(center, radius, a0, a1, n, height):
    call(scenes.seam_arc, center, radius, a0, a1, n, height)


@SETTINGS
@given(
    control=hostile_or(
        hnp.arrays(
            np.float64, st.tuples(st.integers(0, 7), st.just(2)), elements=st.floats(-500.0, 500.0)
        ),
        any_array(),
    ),
    n=count(),
    height=scalar(),
)
def test_seam_spline_hostile(control, n, height):
    call(scenes.seam_spline, control, n, height)


@SETTINGS
@given(
    rng=rng_or_junk(),
    center=vec(2),
    size=scalar(1.0, 500.0),
    height=scalar(),
    n=count(),
    kind=st.sampled_from([None, "line", "arc", "spline", "zigzag", 3]),
)
def test_random_planar_seam_hostile(rng, center, size, height, n, kind):
    call(scenes.random_planar_seam, rng, center, size, height, n, kind)


@SETTINGS
@given(
    n=count(4, 30),
    rng=rng_or_junk(),
    center=vec(3),
    size=scalar(1.0, 500.0),
    depth=scalar(1.0, 100.0),
    kind=st.sampled_from(["spline", "saddle", "helix", None]),
)
def test_seam_spatial_hostile(n, rng, center, size, depth, kind):
    call(scenes.seam_spatial, n, rng, center, size, depth, kind)


@SETTINGS
@given(
    rng=rng_or_junk(),
    n=count(6, 40),
    center=vec(3),
    extent=hostile_or(st.floats(1.0, 500.0), vec(3, 1.0, 500.0)),
)
def test_rig_3d_hostile(rng, n, center, extent):
    call(scenes.rig_3d, rng, n, center, extent)


@SETTINGS
@given(rows=count(2, 12), cols=count(2, 12), square=scalar(1.0, 100.0))
def test_chessboard_hostile(rows, cols, square):
    call(scenes.chessboard, rows, cols, square)


@settings(SETTINGS, max_examples=40)
@given(
    rng=rng_or_junk(),
    cam=cameras,
    n_views=count(1, 4),
    rows=count(2, 8),
    cols=count(2, 8),
    square=scalar(5.0, 40.0),
    tilt=hostile_or(st.just((0.3, 0.6)), any_array()),
    fill=hostile_or(st.just((0.4, 0.7)), any_array()),
    margin=scalar(0.0, 50.0),
    max_tries=count(1, 50),
)
def test_chessboard_views_hostile(
    rng, cam, n_views, rows, cols, square, tilt, fill, margin, max_tries
):
    views = call(
        scenes.chessboard_views,
        rng,
        cam,
        n_views,
        rows,
        cols,
        square,
        intr=INTR,
        tilt=tilt,
        fill=fill,
        margin=margin,
        max_tries=max_tries,
    )
    if views is not None:
        assert len(views) == n_views and all(v.shape == (4, 4) for v in views)


# ---- noise ---------------------------------------------------------------------------------------

pixels = hostile_or(
    hnp.arrays(
        np.float64, st.tuples(st.integers(0, 10), st.just(2)), elements=st.floats(0.0, 1280.0)
    ),
    any_array(),
)


@SETTINGS
@given(uv=pixels, sigma=scalar(0.0, 5.0), rng=rng_or_junk())
def test_add_pixel_noise_hostile(uv, sigma, rng):
    call(
        scenes.add_pixel_noise,
        uv,
        sigma,
        rng,
        shape=np.shape(uv) if isinstance(uv, np.ndarray) else None,
    )


@SETTINGS
@given(
    cam_or_K=hostile_or(st.sampled_from([CAM, INTR, INTR.K]), any_array()),
    uv=pixels,
    k1=scalar(-0.5, 0.5),
    k2=scalar(-0.5, 0.5),
)
def test_distort_radial_hostile(cam_or_K, uv, k1, k2):
    call(
        scenes.distort_radial,
        cam_or_K,
        uv,
        k1,
        k2,
        shape=np.shape(uv) if isinstance(uv, np.ndarray) else None,
    )


@SETTINGS
@given(
    value=hostile_or(st.floats(-500.0, 500.0), any_array()),
    sigma=scalar(0.0, 5.0),
    rng=rng_or_junk(),
)
def test_perturb_hostile(value, sigma, rng):
    call(scenes.perturb, value, sigma, rng)


@SETTINGS
@given(q=joint_angles, sigma=hostile_or(st.floats(0.0, 0.1), any_array()), rng=rng_or_junk())
def test_joint_noise_hostile(q, sigma, rng):
    call(
        scenes.joint_noise, q, sigma, rng, shape=np.shape(q) if isinstance(q, np.ndarray) else None
    )


# ---- the eye-in-hand scene -------------------------------------------------------------------


@settings(SETTINGS, max_examples=25)
@given(
    seed=st.integers(0, 2**32),
    n=count(2, 30),
    heights=hostile_or(st.just((-200.0, 100.0)), any_array()),
    distances=hostile_or(st.just((300.0, 600.0)), any_array()),
    rolls=hostile_or(st.just((0.0, 0.0)), any_array()),
    kind=st.sampled_from([None, "line", "arc", "spiral"]),
    max_tries=hostile_or(st.just(100), st.sampled_from([0, -3, 1.5, None])),
)
def test_eye_in_hand_scene_hostile(seed, n, heights, distances, rolls, kind, max_tries):
    scene = call(
        scenes.eye_in_hand_scene,
        np.random.default_rng(seed),
        n=n,
        heights=heights,
        distances=distances,
        rolls=rolls,
        kind=kind,
        max_tries=max_tries,
    )
    if scene is not None:
        assert scene.points.shape == (n, 3) and scene.uv.shape == (n, 2)
        assert finite_camera(scene.camera) and np.all(np.isfinite(scene.uv))


def test_the_success_paths_are_reachable():
    """The hostile tests above accept a ValueError; make sure good input does not raise one."""
    rng = np.random.default_rng(11)
    cam1, cam2 = scenes.stereo_rig(200.0, None, 1000.0, INTR)
    assert finite_camera(cam1) and finite_camera(cam2)
    X = scenes.rig_3d(rng, 20, (0.0, 0.0, 0.0), 200.0)
    assert scenes.in_view(cam1, X, INTR).all()
    assert scenes.true_pixels(cam1, X).shape == (20, 2)
    assert len(scenes.chessboard_views(rng, CAM, 3, 6, 8, 20.0)) == 3
    scene = scenes.eye_in_hand_scene(rng, n=10)
    assert scene.points.shape == (10, 3)
    assert scenes.seam_spatial(10, rng).shape == (10, 3)


# Defects found by the tests above (project issue 7), now fixed in eyebench.scenes: each
# call must raise a ValueError naming the problem.
FIXED_DEFECTS = [
    pytest.param(
        lambda: scenes.true_pixels(CAM, np.zeros((1, 3)), np.zeros(3)),
        id="true_pixels-dist-of-3-gives-cv2.error",
    ),
    pytest.param(
        lambda: scenes.true_pixels(CAM, np.zeros((1, 3)), [np.nan] * 5),
        id="true_pixels-nan-dist-gives-nan-pixels",
    ),
    pytest.param(
        lambda: scenes.chessboard(2**20, 2**20, 1.0), id="chessboard-huge-count-gives-MemoryError"
    ),
    pytest.param(
        lambda: scenes.Intrinsics(7.5e15, 1.0, 2.4e292, 0.0, 0.0, 1, 1).K,
        id="Intrinsics-K-overflows",
    ),
    pytest.param(
        lambda: scenes.random_planar_seam(np.random.default_rng(0), [0.0, 0.0], 3.9e154, 0.0, 2),
        id="random_planar_seam-huge-size",
    ),
    pytest.param(
        lambda: scenes.distort_radial(CAM, [[3e157, 3e157]], 0.0, 0.0), id="distort_radial-overflow"
    ),
    pytest.param(lambda: scenes.look_at([0.0] * 3, [7.7e153] * 3), id="look_at-huge-eye"),
    pytest.param(lambda: scenes.chessboard(2, 12, 1.6e307), id="chessboard-huge-square"),
    pytest.param(
        lambda: scenes.seam_spatial(4, np.random.default_rng(0), (0, 0, 0), 2e154, kind="saddle"),
        id="seam_spatial-huge-size",
    ),
    pytest.param(
        lambda: scenes.PUMA560.ik(scenes.PUMA560.fk(np.zeros(6)), np.zeros(6), restarts=None),
        id="ik-restarts-None-gives-TypeError",
    ),
]


@pytest.mark.parametrize("call_", FIXED_DEFECTS)
def test_fixed_scene_defects(call_):
    with pytest.raises(ValueError, match=r"\w"):
        call_()


def test_absurd_counts_are_refused_not_allocated():
    """A count no machine can hold must be a ValueError, not a MemoryError after trying."""
    with pytest.raises(ValueError):
        scenes.seam_line([0, 0, 0], [1, 0, 0], 2**62)
