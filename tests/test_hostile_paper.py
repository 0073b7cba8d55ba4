"""Hostile input to the paper's public API: random shapes, dtypes, NaN, inf, empty arrays and
huge or tiny coordinates. Every call either returns finite output of the right shape or raises
a ValueError (DegenerateGeometryError included) with a message; nothing else."""

import numpy as np
import pytest
from _hostile import arrays, elements
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from eyebench import paper

CAM = paper.PaperCamera(0.3, -0.8, 0.1, (200.0, -300.0, 700.0), 16.0, 90.0, -95.0, 320.0, 240.0)
P1 = paper.projection_matrix(CAM)
P2 = paper.projection_matrix(
    paper.PaperCamera(-0.2, -0.8, 0.0, (700.0, -300.0, 700.0), 16.0, 90.0, -95.0, 320.0, 240.0)
)


def call(fn, *args, expect_rows=None, width=3, **kwargs):
    try:
        out = fn(*args, **kwargs)
    except ValueError as exc:  # DegenerateGeometryError is a ValueError
        assert str(exc), "an error must say what is wrong"
        return
    if isinstance(out, tuple):  # errors="mask": flagged rows may be NaN, the others finite
        out, ok = out
        assert ok.dtype == bool and np.all(np.isfinite(out[ok]))
        assert np.all(np.isnan(out[~ok]))
    else:
        assert np.all(np.isfinite(out)), "unflagged output must be finite"
    if expect_rows is not None:
        assert out.shape == (expect_rows, width)


SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def rows(a):
    return a.shape[0] if getattr(a, "ndim", 0) == 2 else None


@SETTINGS
@given(uv=arrays(2), axis=st.sampled_from(["x", "y", "z", "w", 3]), value=elements,
       variant=st.sampled_from(["printed", "corrected", "bogus"]), psi_zero=st.booleans(),
       errors=st.sampled_from(["raise", "mask"]))  # fmt: skip
def test_backproject_hostile(uv, axis, value, variant, psi_zero, errors):
    call(paper.backproject, CAM, uv, axis, value, variant, psi_zero=psi_zero, errors=errors,
         expect_rows=rows(uv))  # fmt: skip


@SETTINGS
@given(points=arrays(3), errors=st.sampled_from(["raise", "mask"]))
def test_project_hostile(points, errors):
    call(paper.project, CAM, points, errors=errors, expect_rows=rows(points), width=2)


@SETTINGS
@given(points=arrays(3), uv=arrays(2))
def test_dlt_hostile(points, uv):
    try:
        P = paper.dlt_calibrate(points, uv)
    except ValueError as exc:
        assert str(exc)
        return
    assert P.shape == (3, 4) and np.all(np.isfinite(P))


@SETTINGS
@given(uv1=arrays(2), uv2=arrays(2), errors=st.sampled_from(["raise", "mask"]))
def test_triangulate_hostile(uv1, uv2, errors):
    call(paper.triangulate, P1, P2, uv1, uv2, errors=errors, expect_rows=rows(uv1))


@SETTINGS
@given(uv=arrays(2), axis=st.sampled_from(["x", "y", "z", None]), value=elements,
       errors=st.sampled_from(["raise", "mask"]))  # fmt: skip
def test_locate_hostile(uv, axis, value, errors):
    call(paper.locate_with_known, P1, uv, axis, value, errors=errors, expect_rows=rows(uv))


@SETTINGS
@given(
    vals=st.lists(elements, min_size=9, max_size=9),
    lens=st.one_of(st.lists(elements, min_size=0, max_size=4), st.just("abc")),
)
def test_camera_hostile(vals, lens):
    try:
        cam = paper.PaperCamera(*vals[:3], lens, *vals[3:8])
    except ValueError as exc:
        assert str(exc)
        return
    assert np.all(np.isfinite(cam.cam2base))


UV1 = np.zeros((1, 2))
# every public function of eyebench.paper that takes a projection matrix, with that argument
# replaced by ``bad``
PROJECTION_ARGUMENTS = {
    "triangulate-P1": ("P1", lambda bad: paper.triangulate(bad, P2, UV1, UV1)),
    "triangulate-P2": ("P2", lambda bad: paper.triangulate(P1, bad, UV1, UV1)),
    "locate_with_known-P": ("P", lambda bad: paper.locate_with_known(bad, UV1, "z", 0.0)),
}
BAD_PROJECTIONS = [
    pytest.param(None, "expected a real numeric array", id="None"),
    pytest.param("P", "expected a real numeric array", id="str"),
    pytest.param(np.eye(3, 4).astype(object), "expected a real numeric array", id="object"),
    pytest.param(np.eye(3, 4) + 1j, "expected real numbers, got complex", id="complex"),
    pytest.param(np.zeros((3, 3)), r"expected shape \(3, 4\), got \(3, 3\)", id="3x3"),
    pytest.param(np.zeros((2, 3, 4)), r"expected shape \(3, 4\), got \(2, 3, 4\)", id="stack"),
    pytest.param(np.full((3, 4), np.nan), "contains 12 NaN or infinite", id="NaN"),
    pytest.param(np.where(np.eye(3, 4) > 0, np.inf, 0.0), "contains 3 NaN or infinite", id="inf"),
]


@pytest.mark.parametrize(("bad", "words"), BAD_PROJECTIONS)
@pytest.mark.parametrize("where", list(PROJECTION_ARGUMENTS))
def test_projection_matrix_arguments(where, bad, words):
    """A bad projection matrix is refused by every function taking one, naming the argument."""
    name, fn = PROJECTION_ARGUMENTS[where]
    with pytest.raises(ValueError, match=f"^{name}: {words}"):
        fn(bad)
