"""Zhang's (1998) real calibration data, and the OpenCV baseline's reproduction of it.

The data (``eyebench/data/zhang1998``, see its README) are 256 corners of a planar model of
8 x 8 squares (inches, z = 0) detected in five images of a 640 x 480 camera with a 6 mm lens.
:func:`load_zhang1998` reads them, :func:`calibrate_zhang1998` calibrates them with
:func:`eyebench.baselines.calibrate_opencv`, and :func:`zhang_table` compares the result with
Zhang's published parameters.

Why the paper's DLT cannot use this target. The paper's eq. (3-1) estimates the 11 entries of P
(a34 = 1) from the linear equations ``a11 x + a12 y + a13 z + a14 - u (a31 x + a32 y + a33 z) =
u`` and its v counterpart. On a planar target z = 0 for every point, so the unknowns a13, a23 and
a33, the third column of P, multiply zero in every equation: the 2N x 11 system has three zero
columns and rank at most 8, whatever the number of points or views, and any value of that column
fits the data equally well. Geometrically a plane only fixes the 3 x 3 homography between the
plane and the image (8 degrees of freedom), not how points off the plane project. Choosing
another world frame does not help: a tilted plane makes a linear combination of the columns, not
a column, undetermined. So :func:`eyebench.paper.dlt_calibrate` (and
:func:`eyebench.baselines.dlt_normalized`) reject coplanar points with a
DegenerateGeometryError; the 11-parameter DLT needs a non-coplanar rig, or several views of a
plane combined by Zhang's method, which OpenCV implements.

Zero skew. OpenCV's camera matrix has no skew term, Zhang's has gamma = 0.2045 px. In normalised
coordinates ``u = alpha x + gamma y + u0``; dropping gamma changes the pixels by at most
``gamma max|y|`` (0.066 px for this data), and :func:`skew_effect` measures what it does to the
calibrated parameters by calibrating, with OpenCV, synthetic pixels made from Zhang's published
camera (with skew) at OpenCV's poses.

Result (OpenCV 5.1, "k1k2"): fx 832.207 (published 832.50, -0.035 %), fy 832.243 (832.53,
-0.035 %), u0 304.068 (303.959, +0.11 px), v0 206.372 (206.585, -0.21 px), k1 -0.22853
(-0.228601), k2 0.19101 (0.190353), RMS 0.3369 px. The skew alone, in the synthetic experiment,
moves fx by -0.284, fy by -0.278, u0 by +0.107 and v0 by -0.212 px: 97 % (fx, fy, u0) to
99.6 % (v0) of each difference; the remainder (under 0.01 px) is far inside OpenCV's own standard
deviations (1.4 px for the focal lengths, 0.7 px for the principal point).
"""

from __future__ import annotations

from importlib.resources import files

import cv2
import numpy as np
import pandas as pd

from eyebench._checks import check_scalar
from eyebench.baselines import CalibrationResult, calibrate_opencv

IMAGE_SIZE = (640, 480)
PUBLISHED = {
    "fx": 832.50,
    "fy": 832.53,
    "skew": 0.2045,
    "u0": 303.959,
    "v0": 206.585,
    "k1": -0.228601,
    "k2": 0.190353,
}
N_VIEWS = 5


def _read(name: str) -> np.ndarray:
    text = files("eyebench").joinpath("data", "zhang1998", name).read_text()
    return np.array(text.split(), dtype=np.float64).reshape(-1, 2)


def load_zhang1998() -> tuple[np.ndarray, list[np.ndarray], dict]:
    """Zhang's model points, his five views' detected corners, and his published calibration.

    Returns
    -------
    model_points : ndarray, shape (256, 3), inches
        Corners of the planar model, z = 0 (4 corners per square, row by row).
    uv : list of 5 ndarray, shape (256, 2), pixels
        Detected corners of each image, in the order of ``model_points``.
    published : dict
        ``fx, fy, skew, u0, v0`` (pixels) and ``k1, k2`` (radial distortion on normalised
        coordinates), from the README; also ``image_size`` (640, 480).
    """
    xy = _read("Model.txt")
    model = np.column_stack([xy, np.zeros(len(xy))])
    uv = [_read(f"data{i}.txt") for i in range(1, N_VIEWS + 1)]
    return model, uv, {**PUBLISHED, "image_size": IMAGE_SIZE}


def calibrate_zhang1998(distortion: str = "k1k2") -> CalibrationResult:
    """Calibrate the five views with :func:`eyebench.baselines.calibrate_opencv`."""
    model, uv, _ = load_zhang1998()
    return calibrate_opencv([model] * N_VIEWS, uv, IMAGE_SIZE, distortion)


def published_camera() -> tuple[np.ndarray, np.ndarray]:
    """Zhang's published ``K`` (with skew), shape (3, 3), and ``(k1, k2, 0, 0, 0)``."""
    p = PUBLISHED
    K = np.array([[p["fx"], p["skew"], p["u0"]], [0.0, p["fy"], p["v0"]], [0.0, 0.0, 1.0]])
    return K, np.array([p["k1"], p["k2"], 0.0, 0.0, 0.0])


def project_with_skew(K, dist, rvec, tvec, points) -> np.ndarray:
    """Pixels of points under a camera whose K has skew (cv2.projectPoints ignores K[0, 1]).

    The distortion acts on normalised coordinates (cv2.projectPoints with K = I), then the full
    K, skew included, maps them to pixels, which is Zhang's model.

    Returns
    -------
    ndarray, shape (N, 2), pixels
    """
    xd = cv2.projectPoints(points, rvec, tvec, np.eye(3), dist)[0][:, 0, :]
    return xd @ K[:2, :2].T + K[:2, 2]


def skew_effect(result: CalibrationResult | None = None, skew: float = PUBLISHED["skew"]) -> dict:
    """What OpenCV's zero-skew model does to the calibration of a camera with Zhang's skew.

    Synthetic, noise-free pixels of Zhang's published camera (skew 0.2045 px) at the poses of
    the OpenCV calibration are calibrated by OpenCV; the differences from the published values
    are the part of the OpenCV-versus-published difference that the missing skew explains.

    Parameters
    ----------
    result : CalibrationResult, optional
        The OpenCV calibration whose poses are used (default :func:`calibrate_zhang1998`).
    skew : float, pixels
        The skew of the synthetic camera (0 gives the control: OpenCV then recovers the
        published values to its convergence tolerance).

    Returns
    -------
    dict
        ``max_pixel_shift`` (``gamma max|y|`` over the data, px), ``rms`` of the zero-skew fit
        (px) and, for ``fx, fy, u0, v0, k1, k2``, the change ``opencv - published``.
    """
    if result is None:
        result = calibrate_zhang1998()
    model, _, _ = load_zhang1998()
    K, dist = published_camera()
    K[0, 1] = check_scalar(skew, "skew")
    synth = [
        project_with_skew(K, dist, r, t, model)
        for r, t in zip(result.rvecs, result.tvecs, strict=True)
    ]
    fit = calibrate_opencv([model] * N_VIEWS, synth, IMAGE_SIZE, "k1k2")
    ys = np.concatenate(
        [
            cv2.projectPoints(model, r, t, np.eye(3), None)[0][:, 0, 1]
            for r, t in zip(result.rvecs, result.tvecs, strict=True)
        ]
    )
    out = {"max_pixel_shift": abs(K[0, 1]) * float(np.abs(ys).max()), "rms": fit.rms}
    for name, value in _opencv_values(fit).items():
        if name != "skew":
            out[name] = float(value - PUBLISHED[name])
    return out


def _opencv_values(result: CalibrationResult) -> dict:
    K, d = result.K, result.dist
    return {
        "fx": K[0, 0],
        "fy": K[1, 1],
        "skew": K[0, 1],
        "u0": K[0, 2],
        "v0": K[1, 2],
        "k1": d[0],
        "k2": d[1],
    }


def zhang_table(result: CalibrationResult | None = None) -> pd.DataFrame:
    """Published versus OpenCV ("k1k2") calibration of Zhang's data.

    Returns
    -------
    pandas.DataFrame
        Columns ``parameter, published, opencv, diff, rel_diff`` (``diff = opencv -
        published``, ``rel_diff = diff / |published|``), one row per ``fx, fy, skew, u0, v0,
        k1, k2`` (pixels, distortion dimensionless) and a row ``rms`` (px; Zhang's paper
        reports 0.335 px for this data, not in the README, so its published value is NaN).
    """
    if result is None:
        result = calibrate_zhang1998()
    ours = _opencv_values(result)
    rows = [(name, PUBLISHED[name], ours[name]) for name in PUBLISHED]
    rows.append(("rms", np.nan, result.rms))
    df = pd.DataFrame(rows, columns=["parameter", "published", "opencv"])
    df["diff"] = df["opencv"] - df["published"]
    df["rel_diff"] = df["diff"] / df["published"].abs()
    return df
