"""Input checks shared by the scenes modules: return the cleaned value or raise ValueError."""

from __future__ import annotations

import numbers

import numpy as np

from eyebench._checks import check_matrix, check_points, check_scalar
from eyebench.paper import PaperCamera

#: Largest length (mm) a scene accepts: 1000 km, far beyond any robot cell, and far enough
#: below the float64 range (1.8e308) that squares, products and norms of scene lengths stay
#: finite (beyond about 1e150 mm they overflow).
MAX_LENGTH = 1e9

#: Largest count (points, views, corners) a scene accepts: an array of 1e7 points is 240 MB;
#: larger requests are refused instead of attempted (MemoryError).
MAX_COUNT = 10_000_000

_LAST_ROW = np.array([0.0, 0.0, 0.0, 1.0])
_LAST_ROW.setflags(write=False)
_EYE3 = np.eye(3)
_EYE3.setflags(write=False)


def check_length(x, name: str, *, positive: bool = False, unit: str = "mm") -> float:
    """A finite real number with ``|x| <= MAX_LENGTH`` (``> 0`` with ``positive``).

    ``unit`` only names the unit in the message (the bound also serves pixels and px/mm).
    """
    x = check_scalar(x, name, positive=positive)
    if abs(x) > MAX_LENGTH:
        raise ValueError(f"{name}: expected |{name}| <= {MAX_LENGTH:g} {unit}, got {x:g}")
    return x


def check_lengths(arr: np.ndarray, name: str) -> np.ndarray:
    """``arr`` (already finite float64) with every ``|x| <= MAX_LENGTH`` mm."""
    if arr.size and np.abs(arr).max() > MAX_LENGTH:
        raise ValueError(
            f"{name}: expected coordinates with |x| <= {MAX_LENGTH:g} mm, got {np.abs(arr).max():g}"
        )
    return arr


def vector3(x, name: str) -> np.ndarray:
    """A finite float64 vector of shape (3,) within ``MAX_LENGTH``, or ValueError."""
    if np.ndim(x) != 1 or np.shape(x)[0] != 3:
        raise ValueError(f"{name}: expected shape (3,), got {np.shape(x)}")
    return check_lengths(check_points(np.reshape(x, (1, 3)), name)[0], name)


def check_camera(cam, name: str = "cam") -> PaperCamera:
    if not isinstance(cam, PaperCamera):
        raise ValueError(
            f"{name}: expected an eyebench.paper.PaperCamera, got {type(cam).__name__}"
        )
    return cam


def check_transform(T, name: str) -> np.ndarray:
    """A (4, 4) rigid transform: orthonormal proper rotation, last row (0, 0, 0, 1)."""
    T = check_matrix(T, name, (4, 4))
    R = T[:3, :3]
    # np.allclose(T[3], (0, 0, 0, 1), atol=1e-12, rtol=0) for a finite T, at a fifth of its cost
    if not (np.abs(T[3] - _LAST_ROW) <= 1e-12).all():
        raise ValueError(f"{name}: last row must be (0, 0, 0, 1), got {T[3]}")
    err = np.abs(R.T @ R - _EYE3).max()
    if err > 1e-9 or np.linalg.det(R) < 0:
        raise ValueError(
            f"{name}: rotation part is not a proper rotation (|R^T R - I| = {err:.2e}, "
            f"det = {np.linalg.det(R):.6f})"
        )
    return T


def check_count(n, name: str, minimum: int, maximum: int = MAX_COUNT) -> int:
    """A Python or NumPy integer in ``[minimum, maximum]``, or ValueError naming ``name``."""
    if isinstance(n, bool) or not isinstance(n, numbers.Integral):
        raise ValueError(f"{name}: expected an integer, got {type(n).__name__} {n!r}")
    if n < minimum:
        raise ValueError(f"{name}: expected an integer >= {minimum}, got {n}")
    if n > maximum:
        raise ValueError(f"{name}: expected an integer <= {maximum}, got {n}")
    return int(n)


def check_rng(rng) -> np.random.Generator:
    if not isinstance(rng, np.random.Generator):
        raise ValueError(f"rng: expected a numpy.random.Generator, got {type(rng).__name__}")
    return rng
