"""The formulas of Li Yan, Wu Lin & Fan Wei (1990), as printed and as geometrically correct.

Section 2, eye-in-hand (:mod:`eyebench.paper.eye_in_hand`): the camera-to-base chain
``mu T1(theta) T2(phi) T3(psi) D``, its psi = 0 form eq. (2-1), the back-projection of an image
point (2-2) and the base coordinates of a point with one known coordinate (2-3)-(2-8).

Section 3, fixed camera (:mod:`eyebench.paper.fixed`): the 11-parameter DLT (3-1), location
from one image with one known coordinate, and two-image triangulation (3-2).

Each public function shows its equation in plain numpy with the equation number (the readable
forms ``fixed.dlt_equations``, ``fixed.triangulation_equations``,
``eye_in_hand.printed_line_cut`` and ``eye_in_hand.corrected_ray_cut``), the reference. The
computation is chosen by input and size: the private C kernels of ``eyebench.paper._small`` for
float64 C-ordered input (triangulation, the corrected back-projection, the DLT up to a size),
else the readable forms for small inputs and the private numpy kernels of
``eyebench.paper._kernels`` for large ones; all are tested equal to the readable forms.

Conventions: ``docs/conventions.md`` and the docstring of :mod:`eyebench.paper.eye_in_hand`.
Errata: ``docs/paper-errata.md`` and :mod:`eyebench.paper.errata`.
"""

from eyebench.paper.eye_in_hand import (
    PAPER_CAM_FROM_CV,
    VARIANTS,
    D_matrix,
    PaperCamera,
    backproject,
    cv_from_paper_pose,
    eq_2_1,
    image_distance,
    image_point_in_base,
    matrix_from_paper_angles,
    opencv_from_paper,
    paper_angles_from_matrix,
    paper_camera_from_cam2base,
    paper_from_cv_pose,
    paper_from_opencv,
    pixel_to_base_matrix,
    project,
    projection_matrix,
    rotation,
)
from eyebench.paper.fixed import dlt_calibrate, locate_with_known, triangulate

__all__ = [
    "PAPER_CAM_FROM_CV",
    "VARIANTS",
    "D_matrix",
    "PaperCamera",
    "backproject",
    "cv_from_paper_pose",
    "dlt_calibrate",
    "eq_2_1",
    "image_distance",
    "image_point_in_base",
    "locate_with_known",
    "matrix_from_paper_angles",
    "opencv_from_paper",
    "paper_angles_from_matrix",
    "paper_camera_from_cam2base",
    "paper_from_cv_pose",
    "paper_from_opencv",
    "pixel_to_base_matrix",
    "project",
    "projection_matrix",
    "rotation",
    "triangulate",
]
