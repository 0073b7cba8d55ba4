"""eyebench: an accuracy study of the object-image relations of Li, Wu & Fan (1990).

Subpackages
-----------
paper      the paper's eye-in-hand and fixed-camera formulas, as printed and as corrected
scenes     synthetic robots (PUMA 560), cameras, weld seams, targets and noise
baselines  OpenCV and textbook methods the paper is compared with
bounds     Cramer-Rao lower bounds under Gaussian pixel noise
"""

from eyebench._errors import DegenerateGeometryError

__version__ = "0.1.0"
__all__ = ["DegenerateGeometryError", "__version__"]
