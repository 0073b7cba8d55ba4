"""Helpers shared by the study modules: conditions, trial indices, per-trial error summaries,
row building and failure reasons.

Nothing here imports pandas: a chunk job builds its rows as numpy columns (:class:`Rows`) and
writes them with pyarrow (:func:`eyebench.study.tidy.write_rows`); :meth:`Rows.frame` builds the
pandas frame for the callers that want one.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np

from eyebench.study.plan import trials_per_chunk
from eyebench.study.tidy import COLUMNS, check_columns, check_frame

if TYPE_CHECKING:
    import pandas as pd


def condition(section: Mapping, sweep: str, x: float, extra_sweeps: tuple[str, ...] = ()) -> dict:
    """The condition of one sweep point: the section's ``nominal`` with ``sweep`` set to ``x``.

    The one condition type of every study (a plain dict of config values in config units).

    Parameters
    ----------
    section : mapping
        A study's config section.
    sweep : str
        A key of ``section["nominal"]``, or one of ``extra_sweeps`` (sweeps of a study that
        change no parameter, e.g. the hand-eye ``budget``: the nominal condition itself).
    x : float
        Value of the swept parameter.

    Returns
    -------
    dict
    """
    cond = dict(section["nominal"])
    if sweep in extra_sweeps:
        return cond
    if sweep not in cond:
        raise ValueError(
            f"sweep: expected one of {sorted(cond) + list(extra_sweeps)}, got {sweep!r}"
        )
    cond[sweep] = float(x)
    return cond


def first_trial(section: Mapping, chunk: int) -> int:
    """Global index of the first trial of a chunk: ``chunk * ceil(trials / chunks)``."""
    return int(chunk) * trials_per_chunk(section)


def trial_rms(err, ok=None) -> tuple[np.ndarray, np.ndarray]:
    """Per-trial RMS of per-point errors; a trial fails if any of its points failed.

    Parameters
    ----------
    err : array-like, shape (T, N)
        Per-point error (e.g. 3D distance, mm), NaN where the method failed.
    ok : array-like of bool, shape (T, N) or None
        Per-point success flag; None: the finite entries of ``err``.

    Returns
    -------
    value : ndarray, shape (T,)
        RMS over the points, NaN for failed trials.
    failed : ndarray of bool, shape (T,)
    """
    err = np.asarray(err, dtype=np.float64)
    ok = np.isfinite(err) if ok is None else np.asarray(ok, dtype=bool) & np.isfinite(err)
    failed = ~np.all(ok, axis=-1)
    with np.errstate(invalid="ignore"):
        value = np.sqrt(np.mean(np.where(ok, err, 0.0) ** 2, axis=-1))
    value[failed] = np.nan
    return value, failed


class Rows:
    """Collects the tidy rows of one job (study, sweep, x, chunk)."""

    def __init__(self, study: str, sweep: str, x: float, chunk: int, first: int):
        self.ids = {"study": study, "sweep": sweep, "x": float(x), "chunk": int(chunk)}
        self.first = int(first)
        self.parts: list[dict[str, np.ndarray]] = []

    def add(
        self,
        method: str,
        variant: str,
        metric: str,
        value,
        failed=None,
        reason="",
    ) -> None:
        """Add one row per trial.

        Parameters
        ----------
        method, variant, metric : str
        value : array-like, shape (T,)
            NaN where failed.
        failed : array-like of bool, shape (T,) or None
            None: ``~isfinite(value)``.
        reason : str or array-like of str, shape (T,)
            Failure reason(s); blanked for the trials that did not fail.
        """
        value = np.asarray(value, dtype=np.float64).ravel()
        failed = ~np.isfinite(value) if failed is None else np.asarray(failed, dtype=bool).ravel()
        value = np.where(failed, np.nan, value)
        if isinstance(reason, str):
            reason = np.full(value.shape, reason or "failed", dtype=object)
        reason = np.where(failed, np.asarray(reason, dtype=object), "")
        n = value.size
        part = {
            **{k: np.full(n, v) for k, v in self.ids.items()},
            "method": np.full(n, method),
            "variant": np.full(n, variant),
            "trial": self.first + np.arange(n),
            "metric": np.full(n, metric),
            "value": value,
            "failed": failed,
            "reason": reason.astype(str),
        }
        self.parts.append({c: part[c] for c in COLUMNS})

    def columns(self) -> dict[str, np.ndarray]:
        """All rows collected as columns, validated against the tidy contract
        (:func:`eyebench.study.tidy.check_columns`)."""
        if not self.parts:
            raise ValueError("no rows were added")
        return check_columns({c: np.concatenate([p[c] for p in self.parts]) for c in COLUMNS})

    def frame(self) -> pd.DataFrame:
        """All rows collected as a tidy frame, validated against the tidy contract."""
        import pandas as pd

        return check_frame(pd.DataFrame(self.columns()))


def failure_reason(exc: BaseException) -> str:
    """One-line failure reason: the exception class and message."""
    return f"{type(exc).__name__}: {exc}".replace("\n", " ")[:300]


def deg(x: float) -> float:
    """Degrees to radians (sweep values are in degrees in the config)."""
    return float(np.deg2rad(x))


def selected_methods(section: Mapping, labels: tuple[str, ...]) -> frozenset[str]:
    """The method labels a study section asks for: its ``methods`` list, or all ``labels``.

    Parameters
    ----------
    section : mapping
        The study's config section; ``methods`` (optional) lists labels ``method`` or
        ``method/variant`` as they appear in the tables (the schema checks the names).
    labels : tuple of str
        Every label the study can run (its ``METHOD_LABELS``).

    Returns
    -------
    frozenset of str

    Raises
    ------
    ValueError
        Naming ``methods`` and the allowed labels, for an empty list or an unknown label (a
        config that bypassed the schema).
    """
    chosen = section.get("methods")
    if chosen is None:
        return frozenset(labels)
    unknown = [m for m in chosen if m not in labels]
    if unknown or not chosen:
        raise ValueError(
            f"methods: expected a non-empty list of {list(labels)}, got {list(chosen)!r}"
        )
    return frozenset(chosen)


#: The per-call count that eyebench's failure messages end with (see eyebench._failures).
_COUNT_SUFFIX = re.compile(r" \(\d+ of \d+ [a-z]+, first at index \d+\)")


def trial_reasons(failed, rerun, default: str) -> np.ndarray:
    """The failure reason of every failed trial, from the method's own exception.

    The batched methods run with ``errors="mask"``, which flags failed points without saying
    why. ``rerun(t)`` runs the method on trial ``t`` alone with ``errors="raise"``; the message
    of the ``ValueError`` (``DegenerateGeometryError`` is one) it raises is that trial's reason,
    without the per-trial count the message ends with (``(3 of 20 points, first at index 0)``),
    so that equal causes count as one in the summary's ``top_reason``. Failures are rare, so the
    reruns cost little.

    Parameters
    ----------
    failed : array-like of bool, shape (T,)
    rerun : callable
        ``rerun(t)`` for a trial index ``t``; raises for a failed trial.
    default : str
        The reason when the rerun raises nothing (e.g. the point was finite but the error
        not).

    Returns
    -------
    ndarray of object, shape (T,)
        ``""`` for the trials that did not fail.
    """
    failed = np.asarray(failed, dtype=bool)
    out = np.full(failed.shape, "", dtype=object)
    for t in np.flatnonzero(failed):
        try:
            rerun(int(t))
        except ValueError as exc:
            out[t] = _COUNT_SUFFIX.sub("", failure_reason(exc))
        else:
            out[t] = default
    return out
