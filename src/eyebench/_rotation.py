"""scipy's ``Rotation.from_matrix`` with its validity test made cheap for proper rotations.

``Rotation.from_matrix`` first tests every matrix (``det > 0``, and ``R R^T`` within 1e-12 of
the identity off the diagonal: ``isclose(R R^T, I, atol=1e-12)``), orthogonalises by SVD the
ones that fail and then converts. The test costs about 55 us a call in SciPy 1.17, three
quarters of a single conversion, and the hand-eye chain converts rotations that are products of
proper rotations thousands of times per trial. :func:`rotation_from_matrix` makes a stricter
test in plain numpy (``|R R^T - I| <= 1e-13`` in every entry, ``det > 0``) and converts the
matrices that pass with ``assume_valid=True``, which is what scipy does with them after its own
test passes; anything else takes scipy's full path (its SVD or its error). The result is
therefore scipy's, bit for bit (``tests/test_rotation_fast.py``).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

__all__ = ["rotation_from_matrix"]

#: Largest ``|R R^T - I|`` taken as orthonormal without scipy's test: ten times stricter than
#: scipy's 1e-12, so that rounding in the two computations of ``R R^T`` cannot matter.
ORTHONORMAL_TOL = 1e-13

_EYE3 = np.eye(3)
_EYE3.setflags(write=False)


def rotation_from_matrix(R) -> Rotation:
    """``Rotation.from_matrix(R)``, bit for bit, with a cheaper test of proper rotations.

    Parameters
    ----------
    R : array-like, shape (3, 3) or (K, 3, 3)
        Rotation matrices.

    Returns
    -------
    scipy.spatial.transform.Rotation

    Raises
    ------
    ValueError
        As ``Rotation.from_matrix`` (e.g. a matrix with ``det <= 0``).
    """
    M = np.asarray(R)
    if M.dtype == np.float64 and M.shape[-2:] == (3, 3) and M.ndim in (2, 3) and M.size:
        # NaN fails both comparisons, so it takes scipy's path too
        with np.errstate(all="ignore"):
            gram = M @ (M.T if M.ndim == 2 else M.transpose(0, 2, 1))
            ok = (np.abs(gram - _EYE3) <= ORTHONORMAL_TOL).all()
        if ok and (np.linalg.det(M) > 0.0).all():
            return Rotation.from_matrix(M, assume_valid=True)
    return Rotation.from_matrix(R)
