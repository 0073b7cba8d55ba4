"""Synthetic scenes: robots, cameras, work-pieces, calibration targets and noise.

Modules
-------
cameras      intrinsics, :func:`look_at`, fixed cameras, stereo rigs, true pixels, visibility
robot        standard-DH forward and inverse kinematics, the PUMA 560, the hand camera
workpieces   weld seams (planar at a known height, spatial), 3-D rig, chessboard views
noise        pixel noise, radial distortion, error in the known coordinate, joint noise
eye_in_hand  the weld-seam eye-in-hand scene drawn per trial

All lengths are mm, angles rad, pixels px; frames and camera axes follow docs/conventions.md
(paper camera optical axis +Y, ``cam2base = [[R, lens], [0, 1]]``). Every generator takes an
explicit ``numpy.random.Generator`` named ``rng``. Scene lengths (coordinates, sizes, radii,
distances) are refused beyond 1e9 mm and counts beyond 1e7 (``_validate.MAX_LENGTH``,
``MAX_COUNT``): far beyond any robot cell, and where squares and products of them would
overflow or the arrays not fit in memory.
"""

from eyebench.scenes.cameras import (
    FIXED_INTRINSICS,
    HAND_INTRINSICS,
    Intrinsics,
    camera_from_pose,
    camera_points,
    fixed_camera,
    in_view,
    look_at,
    optical_axis,
    stereo_rig,
    true_pixels,
)
from eyebench.scenes.eye_in_hand import PUMA560_Q_DOWN, EyeInHandScene, eye_in_hand_scene
from eyebench.scenes.noise import add_pixel_noise, distort_radial, joint_noise, perturb
from eyebench.scenes.robot import (
    CAM2FLANGE_DEFAULT,
    PUMA560,
    PUMA560_QN,
    DHRobot,
    hand_camera,
    place_hand_camera,
)
from eyebench.scenes.workpieces import (
    SEAM_KINDS,
    chessboard,
    chessboard_views,
    random_planar_seam,
    rig_3d,
    seam_arc,
    seam_line,
    seam_spatial,
    seam_spline,
)

__all__ = [
    "CAM2FLANGE_DEFAULT",
    "FIXED_INTRINSICS",
    "HAND_INTRINSICS",
    "PUMA560",
    "PUMA560_QN",
    "PUMA560_Q_DOWN",
    "SEAM_KINDS",
    "DHRobot",
    "EyeInHandScene",
    "Intrinsics",
    "add_pixel_noise",
    "camera_from_pose",
    "camera_points",
    "chessboard",
    "chessboard_views",
    "distort_radial",
    "eye_in_hand_scene",
    "fixed_camera",
    "hand_camera",
    "in_view",
    "joint_noise",
    "look_at",
    "optical_axis",
    "perturb",
    "place_hand_camera",
    "random_planar_seam",
    "rig_3d",
    "seam_arc",
    "seam_line",
    "seam_spatial",
    "seam_spline",
    "stereo_rig",
    "true_pixels",
]
