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


@pytest.mark.parametrize("bad", [None, "P", np.zeros((3, 3)), np.full((3, 4), np.nan)])
def test_projection_matrix_arguments(bad):
    with pytest.raises(ValueError):
        paper.triangulate(bad, P2, np.zeros((1, 2)), np.zeros((1, 2)))
