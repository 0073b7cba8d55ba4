"""Per-job random seeds derived from the job's identity.

A job is identified by ``(base_seed, study, sweep, x, chunk)``. Its seed is a hash of that
identity (BLAKE2b of a canonical text form), so the seed of a job does not depend on which other
jobs exist or in which order they run: adding a sweep point, a chunk or a study changes no
existing number.
"""

from __future__ import annotations

import hashlib

import numpy as np

from eyebench._checks import check_scalar


def canonical_x(x: float) -> str:
    """Canonical text of a sweep value, shared by seeds and file paths.

    ``repr`` of the float64 value: the shortest string that round-trips, so ``1``, ``1.0`` and
    ``np.float64(1)`` give the same text, and distinct floats give distinct texts.

    Parameters
    ----------
    x : float
        Sweep value, in the unit of the swept parameter.

    Returns
    -------
    str
    """
    x = check_scalar(x, "x")
    if x == 0.0:  # -0.0 and 0.0 are the same sweep point
        x = 0.0
    return repr(float(x))


def job_seed(base_seed: int, study: str, sweep: str, x: float, chunk: int) -> int:
    """Seed of one Monte-Carlo job, a hash of its identity.

    Parameters
    ----------
    base_seed : int
        The experiment's base seed (config ``base_seed``), >= 0.
    study : str
        Study name, e.g. ``"eye_in_hand"``.
    sweep : str
        Name of the swept parameter, e.g. ``"sigma_px"``.
    x : float
        Value of the swept parameter.
    chunk : int
        Chunk index, >= 0.

    Returns
    -------
    int
        A seed in [0, 2**63).
    """
    if isinstance(chunk, bool) or not isinstance(chunk, int | np.integer) or chunk < 0:
        raise ValueError(f"chunk: expected a non-negative integer, got {chunk!r}")
    for name, s in (("study", study), ("sweep", sweep)):
        if not isinstance(s, str) or not s or "|" in s:
            raise ValueError(f"{name}: expected a non-empty string without '|', got {s!r}")
    # the key "base_seed|study|sweep|x|chunk" of group_seed, x in canonical text
    return group_seed(base_seed, study, sweep, canonical_x(x), int(chunk))


def job_rng(base_seed: int, study: str, sweep: str, x: float, chunk: int) -> np.random.Generator:
    """The generator of one job: ``np.random.default_rng(job_seed(...))``.

    Parameters are those of :func:`job_seed`.

    Returns
    -------
    numpy.random.Generator
    """
    return np.random.default_rng(job_seed(base_seed, study, sweep, x, chunk))


def group_seed(base_seed: int, *parts: object) -> int:
    """Seed for a derived computation (e.g. a bootstrap) identified by ``parts``.

    Parameters
    ----------
    base_seed : int
        Base seed, >= 0.
    *parts : object
        Identity of the computation; floats are written with :func:`canonical_x`.

    Returns
    -------
    int
        A seed in [0, 2**63).
    """
    if isinstance(base_seed, bool) or not isinstance(base_seed, int | np.integer) or base_seed < 0:
        raise ValueError(f"base_seed: expected a non-negative integer, got {base_seed!r}")
    texts = [canonical_x(p) if isinstance(p, float) else str(p) for p in parts]
    key = "|".join([str(int(base_seed)), *texts])
    digest = hashlib.blake2b(key.encode("utf-8"), digest_size=8).digest()
    return int.from_bytes(digest, "little") >> 1
