"""Synthetic cameras that look like real ones: presets derived from the shipped real data.

The first synthetic cameras of the study (``legacy_hand``, ``legacy_fixed``) have narrow fields
of view (the hand camera: fx about 2000 px on 640 x 480, 18 degrees) and no lens distortion, so
that unmodelled distortion hardly moves a point near the image centre. Real cameras are wider
and distorted. Each preset here copies one real camera of ``eyebench/data/``: its image size,
its focal length and principal point, and its distortion (OpenCV's ``k1 k2 p1 p2 k3``), all from
an OpenCV calibration of the shipped data (the test ``tests/test_scenes_presets.py`` repeats
each calibration and checks these numbers):

============== ================= =========== ======== ======= ======= ============================
preset         data set          image (px)  fx (px)  HFOV    k1      calibration RMS (px)
============== ================= =========== ======== ======= ======= ============================
kuka_hand      ali2019_kuka1     1928 x 1208 2058.8   50.2 deg -0.115 0.117 (30 views, 476 corners)
heikkila_fixed heikkila1997      768 x 576   1037.3   40.6 deg -0.214 0.072 (one view, 491 points)
stereo_left    opencv_stereo     640 x 480   536.1    61.7 deg -0.265 0.408 (13 views, 54 corners)
============== ================= =========== ======== ======= ======= ============================

The paper's model needs the focal length split into an image distance ``f`` (mm) and pixel
scales ``Ku``, ``Kv`` (px/mm); a calibration gives only the products ``Ku f``, ``-Kv f``. The
split uses a pixel pitch typical of each camera's sensor (written next to each preset); it does
not change a single pixel (only ``Ku f`` enters the projection), but it does set the
millimetre length of the paper's image-plane vector (x', f, z'), and so the size of the printed
formula's error (erratum E8 of docs/paper-errata.md), which is why the assumption is stated.

The distortion of a preset is the real camera's; the studies' distortion sweeps scale it or set
``k1`` over the real range (about -0.3 to 0.1 for the three cameras).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from eyebench.scenes.cameras import FIXED_INTRINSICS, HAND_INTRINSICS, Intrinsics

__all__ = [
    "CAMERA_PRESETS",
    "CameraPreset",
    "camera_preset",
    "covered_radius",
    "preset_intrinsics",
]


@dataclass(frozen=True)
class CameraPreset:
    """A synthetic camera modelled on a real one.

    Parameters
    ----------
    name : str
        The preset's name (the config's ``camera`` key).
    intrinsics : Intrinsics
        Image distance, pixel scales, principal point and image size.
    dist : tuple of 5 float
        OpenCV distortion ``(k1, k2, p1, p2, k3)`` of the real camera (zeros for the legacy
        cameras).
    source : str
        Where the numbers come from.
    """

    name: str
    intrinsics: Intrinsics
    dist: tuple[float, float, float, float, float]
    source: str

    @property
    def dist_array(self) -> np.ndarray:
        """``dist`` as a float64 array, shape (5,)."""
        return np.array(self.dist, dtype=np.float64)

    @property
    def hfov_deg(self) -> float:
        """Horizontal field of view, degrees (pinhole, no distortion)."""
        intr = self.intrinsics
        return float(np.degrees(2.0 * np.arctan(intr.width / 2.0 / abs(intr.Ku * intr.f))))


def preset_intrinsics(
    fx: float, fy: float, cx: float, cy: float, width: int, height: int, pitch_mm: float
) -> Intrinsics:
    """The paper's intrinsics of an OpenCV camera matrix, given the sensor's pixel pitch.

    Parameters
    ----------
    fx, fy : float, px
        OpenCV focal lengths (``fx = Ku f``, ``fy = -Kv f``, v growing downwards).
    cx, cy : float, px
        Principal point.
    width, height : int, px
        Image size.
    pitch_mm : float, mm
        Horizontal pixel pitch; ``Ku = 1 / pitch``, ``f = fx / Ku``, ``Kv = -fy / f``.

    Returns
    -------
    Intrinsics
    """
    if not pitch_mm > 0.0:
        raise ValueError(f"pitch_mm: expected a positive pixel pitch in mm, got {pitch_mm!r}")
    Ku = 1.0 / pitch_mm
    f = fx / Ku
    return Intrinsics(f=f, Ku=Ku, Kv=-fy / f, u0=cx, v0=cy, width=width, height=height)


CAMERA_PRESETS: dict[str, CameraPreset] = {
    # The first synthetic cameras, kept selectable (config ``camera: legacy_hand``/``legacy_fixed``)
    "legacy_hand": CameraPreset(
        "legacy_hand", HAND_INTRINSICS, (0.0,) * 5, "synthetic: 16 mm lens, 640 x 480 CCD"
    ),
    "legacy_fixed": CameraPreset(
        "legacy_fixed", FIXED_INTRINSICS, (0.0,) * 5, "synthetic: 12 mm lens, 1280 x 1024"
    ),
    # Ali et al. 2019, KUKA set 1: OpenCV calibrateCamera (k1 k2 p1 p2 k3) on all 30 views.
    # Pixel pitch 5.86 um (a 1928 x 1208 sensor of the IMX174 class): f = 12.06 mm, a 12 mm lens.
    "kuka_hand": CameraPreset(
        "kuka_hand",
        preset_intrinsics(2058.849, 2059.500, 962.186, 610.136, 1928, 1208, 0.00586),
        (-0.114958, 0.163682, 0.000308, 0.000256, -0.058530),
        "ali2019_kuka1: calibrateCamera, 30 views, RMS 0.117 px",
    ),
    # Heikkila & Silven 1997 rig: calibrateCamera (k1 k2 p1 p2 k3) from the DLT's K, one view of
    # 491 non-coplanar points. Pixel pitch 8.3 um (a 768 x 576 CCD of the 2/3 inch class).
    "heikkila_fixed": CameraPreset(
        "heikkila_fixed",
        preset_intrinsics(1037.278, 1033.918, 367.305, 306.674, 768, 576, 0.0083),
        (-0.213598, 0.162106, 0.0000764, -0.000296, 0.166109),
        "heikkila1997: calibrateCamera on data3d, RMS 0.072 px (0.956 px without distortion)",
    ),
    # OpenCV's stereo sample, left camera: calibrateCamera (k1 k2 p1 p2 k3) on 13 views.
    # Pixel pitch 6.0 um (a 640 x 480 sensor of the 1/4 inch class).
    "stereo_left": CameraPreset(
        "stereo_left",
        preset_intrinsics(536.065, 536.008, 342.370, 235.532, 640, 480, 0.0060),
        (-0.265117, -0.046615, 0.001832, -0.000315, 0.252180),
        "opencv_stereo: calibrateCamera on the 13 left views, RMS 0.408 px",
    ),
}


def camera_preset(name: str) -> CameraPreset:
    """The preset called ``name`` (ValueError naming the known presets otherwise)."""
    try:
        return CAMERA_PRESETS[name]
    except (KeyError, TypeError):
        raise ValueError(
            f"camera: expected one of {sorted(CAMERA_PRESETS)}, got {name!r}"
        ) from None


def covered_radius(intr: Intrinsics, uv) -> float:
    """How far from the principal point the pixels reach, as a fraction of the image's corner.

    Parameters
    ----------
    intr : Intrinsics
        The camera (principal point and image size).
    uv : array-like, shape (..., 2), pixels

    Returns
    -------
    float
        ``max |uv - (u0, v0)|`` over the pixels, divided by the distance from the principal
        point to the farthest image corner: 1 means the points reach a corner of the image.
    """
    uv = np.asarray(uv, dtype=np.float64).reshape(-1, 2)
    if uv.size == 0:
        raise ValueError("uv: expected at least one pixel")
    corners = np.array(
        [[0.0, 0.0], [intr.width, 0.0], [0.0, intr.height], [intr.width, intr.height]]
    )
    reach = np.max(np.hypot(corners[:, 0] - intr.u0, corners[:, 1] - intr.v0))
    return float(np.max(np.hypot(uv[:, 0] - intr.u0, uv[:, 1] - intr.v0)) / reach)
