"""Zhang's (1998) real data: OpenCV reproduces the published calibration; the DLT cannot use it.

Published values: Zhang, MSR-TR-98-71, as listed in src/eyebench/data/zhang1998/README.md.
"""

import cv2
import numpy as np
import pytest

import eyebench
from eyebench.baselines import dlt_normalized
from eyebench.paper import dlt_calibrate
from eyebench.zhang import (
    calibrate_zhang1998,
    load_zhang1998,
    project_with_skew,
    published_camera,
    skew_effect,
    zhang_table,
)


@pytest.fixture(scope="module")
def result():
    return calibrate_zhang1998()


def test_loader_shapes_and_order():
    model, uv, published = load_zhang1998()
    assert model.shape == (256, 3) and np.all(model[:, 2] == 0.0)
    assert len(uv) == 5 and all(u.shape == (256, 2) for u in uv)
    # first square of Model.txt: corners (0, -0.5), (0.5, -0.5), (0.5, 0), (0, 0) inches
    np.testing.assert_array_equal(model[:4, :2], [[0, -0.5], [0.5, -0.5], [0.5, 0], [0, 0]])
    np.testing.assert_allclose(
        uv[0][0], [63.43921044061905, 405.57679766845445], rtol=0, atol=1e-12
    )
    assert all(np.all((u >= 0) & (u < [640, 480])) for u in uv)
    assert published["fx"] == 832.50 and published["image_size"] == (640, 480)


def test_opencv_reproduces_the_published_calibration(result):
    _, _, pub = load_zhang1998()
    assert result.converged
    assert abs(result.K[0, 0] / pub["fx"] - 1.0) < 1e-3
    assert abs(result.K[1, 1] / pub["fy"] - 1.0) < 1e-3
    assert abs(result.K[0, 2] - pub["u0"]) < 1.0
    assert abs(result.K[1, 2] - pub["v0"]) < 1.0
    # the radial terms agree to 1 % (k2, the weaker one) and 0.1 % (k1)
    assert abs(result.dist[0] / pub["k1"] - 1.0) < 1e-3
    assert abs(result.dist[1] / pub["k2"] - 1.0) < 1e-2
    # Zhang reports an RMS of 0.335 px for his (skewed) fit of these data
    assert 0.30 < result.rms < 0.37


def test_zero_skew_explains_most_of_the_difference(result):
    table = zhang_table(result).set_index("parameter")
    effect = skew_effect(result)
    control = skew_effect(result, skew=0.0)
    # without skew the synthetic camera is recovered exactly: the effect is the skew's alone
    for name in ("fx", "fy", "u0", "v0"):
        assert abs(control[name]) < 1e-6
    # dropping gamma y moves no pixel by more than gamma max|y| ...
    assert effect["max_pixel_shift"] == pytest.approx(0.2045 * 0.323, rel=0.01)
    assert effect["rms"] < effect["max_pixel_shift"]
    # ... and accounts for more than 90 % of each OpenCV-minus-published difference
    for name in ("fx", "fy", "u0", "v0"):
        diff = table.loc[name, "diff"]
        assert abs(diff - effect[name]) < 0.1 * abs(diff)


def test_project_with_skew_matches_the_explicit_model():
    model, _, _ = load_zhang1998()
    K, dist = published_camera()
    rvec, tvec = np.array([0.1, -0.2, 0.05]), np.array([-3.0, -2.0, 12.0])
    uv = project_with_skew(K, dist, rvec, tvec, model)
    R = cv2.Rodrigues(rvec)[0]
    Xc = model @ R.T + tvec
    x, y = Xc[:, 0] / Xc[:, 2], Xc[:, 1] / Xc[:, 2]
    r2 = x**2 + y**2
    f = 1 + dist[0] * r2 + dist[1] * r2**2
    xd, yd = x * f, y * f
    expected = np.column_stack([K[0, 0] * xd + K[0, 1] * yd + K[0, 2], K[1, 1] * yd + K[1, 2]])
    np.testing.assert_allclose(uv, expected, rtol=0, atol=1e-9)


def test_zhang_table(result):
    table = zhang_table(result)
    assert list(table.columns) == ["parameter", "published", "opencv", "diff", "rel_diff"]
    assert list(table["parameter"]) == ["fx", "fy", "skew", "u0", "v0", "k1", "k2", "rms"]
    row = table.set_index("parameter").loc["fx"]
    assert row["opencv"] == result.K[0, 0]
    assert row["diff"] == pytest.approx(result.K[0, 0] - 832.50)
    assert row["rel_diff"] == pytest.approx((result.K[0, 0] - 832.50) / 832.50)


@pytest.mark.parametrize("dlt", [dlt_calibrate, dlt_normalized])
def test_planar_target_is_degenerate_for_the_dlt(dlt):
    model, uv, _ = load_zhang1998()
    with pytest.raises(eyebench.DegenerateGeometryError, match="coplanar.*non-coplanar rig"):
        dlt(model, uv[0])
    # eq. (3-1) with a34 = 1 stacked over all five views: rank 8 of 11, the third column of P
    # (a13, a23, a33) is undetermined, whatever the number of points or views
    Xh = np.column_stack([model, np.ones(256)])
    zeros = np.zeros((256, 4))
    A = np.vstack(
        [
            np.vstack(
                [
                    np.column_stack([Xh, zeros, -u[:, :1] * model]),
                    np.column_stack([zeros, Xh, -u[:, 1:] * model]),
                ]
            )
            for u in uv
        ]
    )
    assert A.shape == (2 * 256 * 5, 11)
    assert np.linalg.matrix_rank(A) == 8
    assert np.all(A[:, [2, 6, 10]] == 0.0)
