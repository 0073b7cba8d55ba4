"""The zero-case map: the paper's z = 0 case against the ray's cut, pixel by pixel."""

import numpy as np
import pytest

from eyebench import paper, scenes
from eyebench.study.eye_in_hand import free_camera
from eyebench.study.zero_cases import LENS_DISTANCE, zero_case_map, zero_case_summary


def test_each_pixel_error_is_the_image_point_against_the_ray_cut_computed_by_hand():
    m = zero_case_map(4, 3)
    cam = free_camera(LENS_DISTANCE, 0.0, scenes.HAND_INTRINSICS)
    uv = m[["u", "v"]].to_numpy()
    p0 = paper.image_point_in_base(cam, uv, False)  # (u, f, v) in base
    lens = cam.lens_array
    d = p0 - lens
    t = -lens[2] / d[:, 2]
    truth = lens + t[:, None] * d  # the ray from the lens cut by z = 0
    zero_case = p0.copy()
    zero_case[:, 2] = 0.0  # x = x0, y = y0 for z = 0
    want = np.linalg.norm(zero_case - truth, axis=1)
    assert m["ok"].all()
    # both sides are a few 100 mm; 1e-9 relative is rounding of two different code paths
    np.testing.assert_allclose(m["err_mm"], want, rtol=1e-9)
    assert (m["err_mm"] > 1.0).all()  # the image point is never on the table: always wrong


def test_summary_and_bad_grid():
    s = zero_case_summary(zero_case_map(4, 3)).iloc[0]
    assert s["p5"] <= s["median"] <= s["p95"] <= s["max"]
    assert s["n"] == 12
    with pytest.raises(ValueError, match="at least 2 x 2"):
        zero_case_map(1, 3)
