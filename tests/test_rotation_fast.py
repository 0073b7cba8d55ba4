"""eyebench._rotation.rotation_from_matrix: scipy's Rotation.from_matrix with a cheaper test.

The fast path hands scipy the matrices that pass a stricter test than scipy's own, with
``assume_valid=True``; scipy then runs the same conversion it runs after its own test passes.
Both sides of each comparison are scipy's conversion of the same input, so exact equality is
the contract here and does not depend on the CPU (no second floating-point route is compared).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from eyebench._rotation import ORTHONORMAL_TOL, rotation_from_matrix


def _rotations(rng: np.random.Generator, k: int) -> np.ndarray:
    return Rotation.random(k, rng=rng).as_matrix()


@pytest.mark.parametrize("k", [1, 2, 45])
def test_proper_rotations_give_scipys_quaternions_exactly(k):
    rng = np.random.default_rng(11)
    R = _rotations(rng, k)
    np.testing.assert_array_equal(
        rotation_from_matrix(R).as_quat(), Rotation.from_matrix(R).as_quat()
    )
    np.testing.assert_array_equal(
        rotation_from_matrix(R[0]).as_quat(), Rotation.from_matrix(R[0]).as_quat()
    )
    assert rotation_from_matrix(R[0]).single and not rotation_from_matrix(R).single


@pytest.mark.parametrize("noise", [1e-15, 1e-13, 1e-12, 1e-10, 1e-3])
def test_near_rotations_get_scipys_orthogonalisation(noise):
    # above ORTHONORMAL_TOL the fast test fails and scipy's own path (its SVD where its test
    # fails) runs: the same result as Rotation.from_matrix at every noise level
    rng = np.random.default_rng(12)
    R = _rotations(rng, 30) + noise * rng.standard_normal((30, 3, 3))
    np.testing.assert_array_equal(
        rotation_from_matrix(R).as_quat(), Rotation.from_matrix(R).as_quat()
    )
    for k in range(3):
        np.testing.assert_array_equal(
            rotation_from_matrix(R[k]).as_quat(), Rotation.from_matrix(R[k]).as_quat()
        )


def test_the_fast_test_is_stricter_than_scipys():
    # scipy orthogonalises once R R^T is 1e-12 off the identity; the fast test stops at 1e-13
    assert ORTHONORMAL_TOL <= 0.1 * 1e-12


def test_improper_and_non_finite_matrices_raise_as_scipy():
    rng = np.random.default_rng(13)
    R = _rotations(rng, 3)
    R[1] = -R[1]  # det = -1
    with pytest.raises(ValueError, match="Non-positive determinant") as ours:
        rotation_from_matrix(R)
    with pytest.raises(ValueError) as theirs:
        Rotation.from_matrix(R)
    assert str(ours.value) == str(theirs.value)
    bad = R[0].copy()
    bad[0, 0] = np.nan
    with pytest.raises(Exception) as ours_nan:
        rotation_from_matrix(bad)
    with pytest.raises(Exception) as theirs_nan:
        Rotation.from_matrix(bad)
    assert type(ours_nan.value) is type(theirs_nan.value)


def test_other_inputs_go_to_scipy():
    # lists and integer matrices take scipy's path (its conversions and checks)
    assert np.array_equal(rotation_from_matrix(np.eye(3, dtype=int)).as_quat(), [0, 0, 0, 1])
    assert np.array_equal(rotation_from_matrix(np.eye(3).tolist()).as_quat(), [0, 0, 0, 1])
    with pytest.raises(ValueError):
        rotation_from_matrix(np.eye(4))
