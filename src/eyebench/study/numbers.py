"""One number format for everything a person reads: findings, verdicts, rankings.

The rule (:data:`SIGNIFICANT` significant digits, trailing zeros dropped; positional notation
from :data:`SMALL` up to :data:`LARGE`, ``a × 10ⁿ`` outside; a unit always) is applied by
:func:`fmt_quantity` and nothing else, so ``1.65e+03 px`` and ``0.0726 mm`` can no longer sit
side by side: they read ``1650 px`` and ``0.0726 mm``. An interval goes between the value and
its unit, ``0.412 [0.398, 0.427] mm``, and counts as one number.

:func:`count_numbers` counts the numbers a sentence carries (a quantity with its interval is
one; equation and section numbers, erratum labels and names such as ``ψ = 0`` or ``a34 = 1``
are not numbers); :class:`Finding` refuses a sentence with more than :data:`MAX_NUMBERS`.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

#: Significant digits of every number a person reads.
SIGNIFICANT = 3
#: Magnitudes in [SMALL, LARGE) are written positionally (0.00123, 1650, 98700).
SMALL = 1e-3
LARGE = 1e6
#: At most this many numbers in one finding; the rest belongs in the table it links to.
MAX_NUMBERS = 3
#: Written for a value that is missing or not finite.
MISSING = "—"

#: Units :func:`fmt_quantity` accepts: a finding never prints a bare number.
UNITS = frozenset(
    {"mm", "px", "deg", "%", "times", "points", "poses", "trials", "views", "1/mm", "squares"}
)

_SUPER = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def fmt_number(value: float, digits: int = SIGNIFICANT) -> str:
    """``value`` with ``digits`` significant digits by the module's single rule (no unit).

    Parameters
    ----------
    value : float
    digits : int
        Significant digits (default :data:`SIGNIFICANT`).

    Returns
    -------
    str
        ``"1650"``, ``"0.0726"``, ``"1.2 × 10⁻¹²"``, ``"0"``; :data:`MISSING` for NaN or
        infinity.
    """
    if value is None:
        return MISSING
    v = float(value)
    if not math.isfinite(v):
        return MISSING
    if v == 0.0:
        return "0"
    rounded = float(f"{v:.{digits - 1}e}")
    exp = math.floor(math.log10(abs(rounded)))
    if SMALL <= abs(rounded) < LARGE:
        decimals = max(digits - 1 - exp, 0)
        text = f"{v:.{decimals}f}"
        if "." in text:
            text = text.rstrip("0").rstrip(".")
        if decimals == 0 and exp >= digits:  # 1654.3 -> 1650: round to the significant digits
            text = str(int(round(v, digits - 1 - exp)))
        return text.replace("-", "−")
    # exp is the exponent after rounding, so the mantissa is in [1, 10)
    mant = f"{v / 10.0**exp:.{digits - 1}f}".rstrip("0").rstrip(".")
    return f"{mant} × 10{str(exp).translate(_SUPER)}".replace("-", "−", 1)


def _check_unit(unit: str) -> str:
    if unit not in UNITS:
        raise ValueError(f"unit: expected one of {sorted(UNITS)}, got {unit!r}")
    return unit


def fmt_quantity(value: float, unit: str, lo: float | None = None, hi: float | None = None) -> str:
    """A value with its unit and, if given, its interval: ``0.412 [0.398, 0.427] mm``.

    Parameters
    ----------
    value : float
    unit : str
        One of :data:`UNITS` (``"times"`` for a ratio, ``"%"`` for a share already in percent).
    lo, hi : float or None
        Interval bounds (both or neither), in the same unit.

    Returns
    -------
    str
    """
    unit = _check_unit(unit)
    if (lo is None) != (hi is None):
        raise ValueError("lo, hi: give both bounds of the interval or neither")
    text = fmt_number(value)
    if text == MISSING:
        return MISSING
    if lo is not None:
        text += f" [{fmt_number(lo)}, {fmt_number(hi)}]"
    return f"{text} {unit}"


def fmt_percent(fraction: float) -> str:
    """A share given as a fraction (0.25) written in percent: ``25 %``."""
    return fmt_quantity(100.0 * float(fraction), "%")


def fmt_ratio(value: float, lo: float | None = None, hi: float | None = None) -> str:
    """A ratio: ``3.2 times`` (``3.2 [2.9, 3.6] times`` with an interval)."""
    return fmt_quantity(value, "times", lo, hi)


#: Units of the swept parameters (``eyebench.study.figures.SWEEP_LABEL``) as written here;
#: ``None``: dimensionless, written without a unit (k1, a scale).
SWEEP_UNITS = {
    "px": "px",
    "deg": "deg",
    "mm": "mm",
    "count": "points",
    "poses": "poses",
    "1": None,
    "1/mm": "1/mm",
}


def fmt_x(value: float, unit: str) -> str:
    """A sweep value with its unit as ``SWEEP_LABEL`` names it (same rule as every number).

    Dimensionless parameters (unit ``"1"``: k1) are written without a unit.
    """
    if unit not in SWEEP_UNITS:
        raise ValueError(f"unit: expected one of {sorted(SWEEP_UNITS)}, got {unit!r}")
    u = SWEEP_UNITS[unit]
    return fmt_number(value) if u is None else fmt_quantity(value, u)


def fmt_rank(value: float, lo: float | None = None, hi: float | None = None) -> str:
    """A rank (1 = best), dimensionless like a count: ``1.5 [1, 2]``."""
    text = fmt_number(value)
    if lo is not None and hi is not None and text != MISSING:
        text += f" [{fmt_number(lo)}, {fmt_number(hi)}]"
    return text


# ---- counting the numbers of a sentence ------------------------------------------------------

#: Names that contain digits but are not numbers of the finding.
NAMES = (
    "R = I, t = 0",
    "ψ = 0",
    "psi = 0",
    "a34 = 1",
    "f = (μ+1)F",
    "f = (μ + 1)F",
    "(μ+1)F",
    "(μ + 1)F",
)
_REFERENCES = [
    re.compile(r"\(\d+-\d+\)"),  # (2-1)
    re.compile(r"\b\d+-\d+\b"),  # 2-2, ranges of equation numbers
    re.compile(r"(?:§|section |sections )\d+(?:\.\d+)*"),  # §3.2, section 3.2
    re.compile(r"\b[\w]*[A-Za-z_][\w]*\d[\w]*\b"),  # E8, a34, k1, cv2, err3d_mm
    re.compile(r"\b\d+[A-Za-z_]\w*\b"),  # 3D, 4x3, 2x
]
_NUM = r"[−+-]?\d+(?:\.\d+)?(?: × 10[⁻⁰¹²³⁴⁵⁶⁷⁸⁹]+)?"
_QUANTITY = re.compile(rf"(?<![\w.]){_NUM}(?:\s*\[\s*{_NUM}\s*,\s*{_NUM}\s*\])?")


def count_numbers(text: str) -> int:
    """How many numbers a sentence carries; a value with its ``[lo, hi]`` interval is one.

    Equation numbers (``(2-1)``, ``2-2``), section numbers (``§3.2``), words with digits
    (``E8``, ``a34``, ``k1``, ``3D``) and the names in :data:`NAMES` are not counted.
    """
    for name in NAMES:
        text = text.replace(name, " ")
    for pattern in _REFERENCES:
        text = pattern.sub(" ", text)
    return len(_QUANTITY.findall(text))


@dataclass(frozen=True)
class Finding:
    """One claim a person reads, with at most :data:`MAX_NUMBERS` numbers.

    Attributes
    ----------
    text : str
        The sentence (reStructuredText inline markup allowed).
    table : str
        Where the rest of the numbers are: a path under ``results/`` (``tables/dlt.csv``).
    """

    text: str
    table: str = ""

    def __post_init__(self) -> None:
        n = count_numbers(self.text)
        if n > MAX_NUMBERS:
            raise ValueError(
                f"a finding carries at most {MAX_NUMBERS} numbers, this one {n}: {self.text!r}"
            )

    def rst(self) -> str:
        """The bullet text: the sentence and, if any, where its table is."""
        return self.text + (f" (table ``{self.table}``)" if self.table else "")
