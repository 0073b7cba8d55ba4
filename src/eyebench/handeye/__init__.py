"""Eye-in-hand end to end: hand-camera calibration, hand-eye methods, seam error budget.

Modules
-------
poses      calibration and measurement robot poses of the PUMA 560 (numerical IK)
calibrate  intrinsics (OpenCV, with the RMS flag), the seven OpenCV hand-eye methods, the
           degenerate-motion checks (exact and within the noise), the detection of TSAI's
           silent identity result and the truth-free check of every result
consistency the least-squares fit of ``G_i X B_i = Z`` and the noise-aware statistics
refine     ``REPROJ(<method>)``: mount and board pose refined on the corners' reprojection
           error, with its covariance
chain      a seam measured with the estimated parameters, by the paper's formulas and OpenCV
budget     the error budget (shares of the seam error per source)

The ``handeye`` study that runs them is :mod:`eyebench.study.handeye`; this package imports
nothing of :mod:`eyebench.study`.

Frames follow docs/conventions.md: ``cam2flange`` is the mount of the **paper** camera frame
(optical axis +Y) unless a name ends in ``_cv`` (OpenCV camera frame, optical axis z).
"""

from eyebench.handeye.budget import BUDGETS, budget_table
from eyebench.handeye.calibrate import (
    HAND_EYE_METHODS,
    METHODS,
    ROBOT_WORLD_METHODS,
    CameraCalibration,
    HandEyeEstimate,
    calibrate_camera_views,
    calibrate_hand_eye,
    check_motion_set,
    check_result,
    cv_from_paper_pose,
    paper_from_cv_pose,
    pose_error,
    rms_flagged,
)
from eyebench.handeye.chain import VARIANTS, estimated_camera, locate_seam
from eyebench.handeye.poses import (
    CalibrationPoses,
    board_pose,
    calibration_poses,
    measurement_pose,
    rotation_spread,
)
from eyebench.handeye.refine import RefinedHandEye, refine_hand_eye, refined_label

__all__ = [
    "BUDGETS",
    "HAND_EYE_METHODS",
    "METHODS",
    "ROBOT_WORLD_METHODS",
    "VARIANTS",
    "CalibrationPoses",
    "CameraCalibration",
    "RefinedHandEye",
    "HandEyeEstimate",
    "board_pose",
    "budget_table",
    "calibrate_camera_views",
    "calibrate_hand_eye",
    "calibration_poses",
    "check_motion_set",
    "check_result",
    "cv_from_paper_pose",
    "estimated_camera",
    "locate_seam",
    "measurement_pose",
    "paper_from_cv_pose",
    "pose_error",
    "refine_hand_eye",
    "refined_label",
    "rms_flagged",
    "rotation_spread",
]
