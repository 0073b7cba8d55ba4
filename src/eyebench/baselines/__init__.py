"""OpenCV and textbook methods the paper's formulas are compared with.

Fixed camera, calibration (:mod:`eyebench.baselines.dlt`, :mod:`eyebench.baselines.calibration`):
    dlt_normalized, dlt_gold_standard, calibrate_opencv (CalibrationResult),
    decompose_projection, projection_from_calibration, reprojection_error
Two-view triangulation (:mod:`eyebench.baselines.triangulation`):
    triangulate_opencv, triangulate_midpoint, triangulate_optimal, fundamental_from_projections,
    triangulate_mid2, triangulate_wmid2 (Lee & Civera 2019), triangulate_lindstrom,
    lindstrom_niter2 (Lindstrom 2010)
mrcal's triangulators behind the same signature (:mod:`eyebench.baselines.mrcal_triangulation`,
imported on use): triangulate_mrcal_mid2, triangulate_mrcal_wmid2, triangulate_mrcal_lindstrom
One image, one known coordinate (:mod:`eyebench.baselines.backprojection`):
    backproject_opencv

Conventions: docs/conventions.md. Projection matrices are base -> pixels, scaled to
``P[2, 3] = 1``; OpenCV poses are those of the OpenCV camera frame (z optical axis).
"""

from eyebench.baselines.backprojection import backproject_opencv
from eyebench.baselines.calibration import DISTORTION_MODELS, CalibrationResult, calibrate_opencv
from eyebench.baselines.dlt import (
    decompose_projection,
    dlt_gold_standard,
    dlt_normalized,
    projection_from_calibration,
    reprojection_error,
)
from eyebench.baselines.triangulation import (
    fundamental_from_projections,
    lindstrom_niter2,
    triangulate_lindstrom,
    triangulate_mid2,
    triangulate_midpoint,
    triangulate_opencv,
    triangulate_optimal,
    triangulate_wmid2,
)

__all__ = [
    "DISTORTION_MODELS",
    "CalibrationResult",
    "backproject_opencv",
    "calibrate_opencv",
    "decompose_projection",
    "dlt_gold_standard",
    "dlt_normalized",
    "fundamental_from_projections",
    "lindstrom_niter2",
    "projection_from_calibration",
    "reprojection_error",
    "triangulate_lindstrom",
    "triangulate_mid2",
    "triangulate_midpoint",
    "triangulate_opencv",
    "triangulate_optimal",
    "triangulate_wmid2",
]
