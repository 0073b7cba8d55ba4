"""Hostile input to eyebench.handeye: random shapes, dtypes (float32, int, object, complex), NaN,
inf, empty arrays, non-rotations and huge or tiny values, in the pattern of
tests/test_hostile_paper.py and tests/test_hostile_scenes.py (project issue 7).

The property: every call either returns finite output of the documented shape or raises a
ValueError (DegenerateGeometryError included) with a message. ``calibrate_hand_eye`` may also
raise its documented RuntimeError, whose message starts with the method name (OpenCV raised,
returned non-finite output, or TSAI's silent ``R = I, t = 0``). Nothing else: no TypeError,
IndexError, cv2.error, LinAlgError, OverflowError, RuntimeWarning.
"""

from datetime import timedelta

import numpy as np
import pytest
from _hostile import elements, hostile_or, junk
from hypothesis import HealthCheck, event, example, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from eyebench import handeye, scenes

TRUE_X = scenes.CAM2FLANGE_DEFAULT
BOARD2BASE = handeye.board_pose([450.0, -150.0, -200.0], 0.0, 8, 11, 8.0)
Q = hnp.arrays(np.float64, 6, elements=st.floats(-3.0, 3.0))


def _scaled(T, s):
    T = T.copy()
    T[..., :3, :3] *= s
    return T


def _reflected(T):
    T = T.copy()
    T[..., :3, 0] *= -1.0
    return T


def _translated(T, t):
    T = T.copy()
    T[..., :3, 3] += t
    return T


def _first(T):
    """One (4, 4) pose out of a hostile stack (or the hostile object itself)."""
    if isinstance(T, np.ndarray) and T.ndim == 3 and len(T):
        return T[0]
    return T


def hostile_poses(v: st.SearchStrategy):
    """Stacks of (V, 4, 4) that are not rigid transforms, or other hostile arrays."""
    good = v.flatmap(lambda n: st.lists(Q, min_size=n, max_size=n)).map(
        lambda qs: scenes.PUMA560.fk(np.reshape(qs, (-1, 6)))
    )
    return st.one_of(
        v.flatmap(lambda n: hnp.arrays(np.float64, (n, 4, 4), elements=elements)),
        st.tuples(good, st.sampled_from([0.0, 1e-3, 2.0, 1e200, -1.0])).map(lambda a: _scaled(*a)),
        good.map(_reflected),
        st.tuples(good, st.sampled_from([1e10, -1e300, np.inf, np.nan])).map(
            lambda a: _translated(*a)
        ),
        good.map(lambda T: T.astype(np.float32)),
        good.map(lambda T: T.astype(complex)),
        good.map(lambda T: T.astype(object)),
        good.map(lambda T: T.round().astype(np.int64)),
        good.map(lambda T: T[..., :3, :]),
        hnp.arrays(
            np.float64, hnp.array_shapes(min_dims=0, max_dims=4, max_side=5), elements=elements
        ),
        st.just(np.zeros((0, 4, 4))),
        junk,
    )


def pose_stack(lo: int = 0, hi: int = 6):
    """Forward kinematics of random joints (V, 4, 4), or a hostile stack."""
    v = st.integers(lo, hi)
    good = v.flatmap(lambda n: st.lists(Q, min_size=n, max_size=n)).map(
        lambda qs: scenes.PUMA560.fk(np.reshape(qs, (-1, 6)))
    )
    return hostile_or(good, hostile_poses(v))


def board2cam_of(G: np.ndarray) -> np.ndarray:
    """The noise-free board poses in the OpenCV camera frame seen from flange poses ``G``."""
    return np.linalg.inv(handeye.cv_from_paper_pose(G @ TRUE_X)) @ BOARD2BASE


def scalar(lo=-1e3, hi=1e3):
    return hostile_or(
        st.floats(lo, hi),
        st.one_of(
            elements,
            st.integers(-5, 5),
            st.sampled_from([None, "1", True, np.float32(1.0), 1 + 2j, [1.0]]),
        ),
    )


# numpy's floating-point warnings are failures here wherever numpy raises them
pytestmark = pytest.mark.filterwarnings("error::RuntimeWarning")

SETTINGS = settings(
    max_examples=100,
    deadline=timedelta(seconds=10),  # a call that takes this long has hung
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)


def call(fn, *args, shape=None, method=None, **kwargs):
    """Apply the property; return the output or None if the call raised a ValueError."""
    try:
        out = fn(*args, **kwargs)
    except ValueError as exc:  # DegenerateGeometryError is a ValueError
        assert str(exc), "an error must say what is wrong"
        event(f"{fn.__name__}: ValueError")
        return None
    except RuntimeError as exc:
        if method is None:
            raise
        assert str(exc).startswith(f"{method}: "), str(exc)
        event(f"{fn.__name__}: RuntimeError")
        return None
    items = out if isinstance(out, tuple | list) else [out]
    for item in items:
        if isinstance(item, np.ndarray | float):
            assert np.all(np.isfinite(item)), "output must be finite"
    if shape is not None:
        assert np.shape(out) == shape, (np.shape(out), shape)
    event(f"{fn.__name__} returned")
    return out


def assert_rigid(T):
    np.testing.assert_allclose(T[:3, :3].T @ T[:3, :3], np.eye(3), atol=1e-9)
    assert np.linalg.det(T[:3, :3]) > 0
    np.testing.assert_array_equal(T[3], [0.0, 0.0, 0.0, 1.0])


# ---- pose conversions and errors -------------------------------------------------------------


@SETTINGS
@given(T=pose_stack())
def test_pose_conversions_hostile(T):
    # any (..., 4, 4) finite array converts (the conversion is a fixed change of axes)
    shape = T.shape if isinstance(T, np.ndarray) and T.ndim >= 2 else None
    for fn in (handeye.paper_from_cv_pose, handeye.cv_from_paper_pose):
        out = call(fn, T, shape=shape)
        if out is not None:
            np.testing.assert_allclose(
                handeye.cv_from_paper_pose(handeye.paper_from_cv_pose(out)), out, atol=1e-9
            )


@SETTINGS
@given(
    T_est=hostile_or(Q.map(scenes.PUMA560.fk), hostile_poses(st.just(1)).map(_first)),
    T_true=hostile_or(Q.map(scenes.PUMA560.fk), hostile_poses(st.just(1)).map(_first)),
)
def test_pose_error_hostile(T_est, T_true):
    out = call(handeye.pose_error, T_est, T_true)
    if out is not None:
        rot, trans = out
        assert 0.0 <= rot <= np.pi + 1e-12 and trans >= 0.0


@SETTINGS
@given(T=pose_stack())
def test_rotation_spread_hostile(T):
    try:
        spread = handeye.rotation_spread(T)
    except ValueError as exc:
        assert str(exc)
        return
    assert isinstance(spread, float)
    event("rotation_spread returned")
    if len(T) < 2:
        assert np.isnan(spread)  # documented: no pair of poses
    else:
        assert 0.0 <= spread <= np.pi + 1e-12


@SETTINGS
@given(
    rms=hostile_or(st.floats(0.0, 10.0), st.one_of(elements, junk, st.just(True))),
    sigma=scalar(0.0, 5.0),
    factor=scalar(0.5, 5.0),
    floor=scalar(0.0, 1.0),
)
def test_rms_flagged_hostile(rms, sigma, factor, floor):
    try:
        flag = handeye.rms_flagged(rms, sigma, factor, floor)
    except ValueError as exc:
        assert str(exc)
        return
    assert isinstance(flag, bool)
    event(f"rms_flagged returned {flag}")
    if not np.isfinite(rms):
        assert flag  # documented: a non-finite RMS is flagged


# ---- the motion set and the hand-eye solvers -------------------------------------------------

tolerances = hostile_or(st.floats(0.0, 1e-2), st.one_of(elements, junk, st.just(-1e-3)))


@SETTINGS
# found by a run of this test: LAPACK's determinant of subnormal rotations divides by zero
@example(G=np.array([[[0.0] + [5e-324] * 3] + [[5e-324] * 4] * 3]), tol=0.0)
@given(G=pose_stack(), tol=tolerances)
def test_check_motion_set_hostile(G, tol):
    try:
        handeye.check_motion_set(G, tol)
    except ValueError as exc:
        assert str(exc)
        return
    # accepted: at least 3 rigid poses with rotations between them
    assert len(G) >= 3 and handeye.rotation_spread(G) > 0.0
    event("check_motion_set accepted")


# Failures found by this test (issue 12 closing notes): OpenCV's TSAI returns a wrong mount on
# noise-free data without raising. Since issue 13 calibrate_hand_eye refuses both (the result
# contradicts the data, eyebench.handeye.check_result); PARK recovers the mount from them.
TSAI_REPEATED_POSE = scenes.PUMA560.fk(
    np.array([[0.0] * 6, [0.0] * 6, [1.0] * 6, [1.0] + [0.0] * 5])
)
TSAI_NEAR_PI = scenes.PUMA560.fk(
    np.array([[0.0] * 6, [3.0, 0, 0, 0, 0, 0], [3.0, 1.0, 0, 2.0, 0, 0], [0.0] * 6])
)


@settings(SETTINGS, max_examples=60)
@example(G=TSAI_REPEATED_POSE, B=None, method="TSAI", tol=1e-3)  # refused (issue 13)
@example(G=TSAI_NEAR_PI, B=None, method="TSAI", tol=1e-3)  # refused (issue 13)
@example(G=TSAI_REPEATED_POSE, B=None, method="PARK", tol=1e-3)  # the same motions suffice
@example(G=TSAI_NEAR_PI, B=None, method="PARK", tol=1e-3)
@given(
    G=pose_stack(3, 6),
    B=hostile_or(st.none(), hostile_poses(st.integers(3, 6))),
    method=hostile_or(st.sampled_from(handeye.METHODS), st.sampled_from(["tsai", "", None, 3])),
    tol=tolerances,
)
def test_calibrate_hand_eye_hostile(G, B, method, tol):
    # B None: the noise-free board poses of G (the success path). The recovered mount is
    # checked when G is float64 (float32 rounding is an error in the data) and the axis test
    # is at least the default (nearly parallel axes amplify rounding without bound).
    consistent = B is None
    if consistent:
        try:
            if not (isinstance(G, np.ndarray) and G.dtype.kind == "f"):
                raise TypeError("no board poses of a non-float G")
            with np.errstate(all="ignore"):  # test data from a hostile G; the call judges it
                B = board2cam_of(G.astype(np.float64))
        except (TypeError, ValueError, np.linalg.LinAlgError):
            B = np.zeros((3, 4, 4))
            consistent = False
    method_name = method if method in handeye.METHODS else None
    est = call(handeye.calibrate_hand_eye, G, B, method, tol, method=method_name)
    if est is not None:
        assert est.method == method
        assert_rigid(est.cam2flange)
        if est.board2base is not None:
            assert_rigid(est.board2base)
        if consistent and G.dtype == np.float64 and tol >= handeye.calibrate.PARALLEL_TOL:
            # noise-free data: recovered to rounding
            rot, trans = handeye.pose_error(est.cam2flange, TRUE_X)
            assert rot < 1e-6 and trans < 1e-4, (method, rot, trans)


# ---- the board ---------------------------------------------------------------------------------


@SETTINGS
@given(
    center=hostile_or(
        hnp.arrays(np.float64, 3, elements=st.floats(-1e3, 1e3)),
        st.one_of(hnp.arrays(np.float64, st.integers(0, 4), elements=elements), junk),
    ),
    yaw=scalar(-7.0, 7.0),
    rows=hostile_or(st.integers(2, 12), st.sampled_from([0, 1, 2.5, None, 2**40])),
    square=scalar(1.0, 50.0),
)
def test_board_pose_hostile(center, yaw, rows, square):
    T = call(handeye.board_pose, center, yaw, rows, 8, square, shape=(4, 4))
    if T is not None:
        assert_rigid(T)


def test_the_success_paths_are_reachable():
    """The hostile tests above accept a ValueError; make sure good input does not raise one."""
    G = G_GOOD
    handeye.check_motion_set(G)
    assert 0.0 < handeye.rotation_spread(G) <= np.pi
    for method in handeye.METHODS:
        est = handeye.calibrate_hand_eye(G, board2cam_of(G), method)
        rot, trans = handeye.pose_error(est.cam2flange, TRUE_X)
        assert rot < 1e-6 and trans < 1e-4, (method, rot, trans)
    assert handeye.rms_flagged(np.inf, 0.2) and not handeye.rms_flagged(0.1, 0.2)


# Defects found by the audit (project issue 7), fixed in eyebench.handeye: each call must raise
# a ValueError naming the problem (before the fix: IndexError, TypeError, RuntimeWarning,
# ComplexWarning, or a result computed from non-rotations).
G_GOOD = scenes.PUMA560.fk(np.random.default_rng(5).uniform(-3.0, 3.0, (6, 6)))
FIXED_DEFECTS = [
    pytest.param(lambda: handeye.rotation_spread(np.zeros(3)), id="rotation_spread-IndexError"),
    pytest.param(
        lambda: handeye.rotation_spread(np.array([[None] * 4] * 4, dtype=object)[None]),
        id="rotation_spread-object-TypeError",
    ),
    pytest.param(
        lambda: handeye.rotation_spread(np.full((3, 4, 4), 1e300)),
        id="rotation_spread-overflow-NaN",
    ),
    pytest.param(
        lambda: handeye.paper_from_cv_pose(np.eye(4).astype(object)),
        id="paper_from_cv_pose-object-TypeError",
    ),
    pytest.param(
        lambda: handeye.cv_from_paper_pose(np.eye(4) + 1j), id="cv_from_paper_pose-complex"
    ),
    pytest.param(lambda: handeye.rms_flagged("0.1", 0.2), id="rms_flagged-str-TypeError"),
    pytest.param(lambda: handeye.rms_flagged(0.1, None), id="rms_flagged-None-TypeError"),
    pytest.param(
        lambda: handeye.check_motion_set(G_GOOD, None),
        id="check_motion_set-parallel_tol-None-TypeError",
    ),
    pytest.param(
        lambda: handeye.check_motion_set(_scaled(G_GOOD, 2.0)),
        id="check_motion_set-scaled-rotations-accepted",
    ),
    pytest.param(
        lambda: handeye.calibrate_hand_eye(
            G_GOOD,
            board2cam_of(G_GOOD),
            "PARK",
            None,
        ),
        id="calibrate_hand_eye-parallel_tol-None-TypeError",
    ),
    pytest.param(
        lambda: handeye.calibrate_hand_eye(
            _reflected(G_GOOD),
            board2cam_of(G_GOOD),
            "PARK",
        ),
        id="calibrate_hand_eye-reflections-accepted",
    ),
]


@pytest.mark.parametrize("call_", FIXED_DEFECTS)
def test_fixed_handeye_defects(call_):
    with pytest.raises(ValueError, match=r"\w"):
        call_()
