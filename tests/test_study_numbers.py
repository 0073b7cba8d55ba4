"""The one number format of everything a person reads, and the numbers-per-finding rule."""

import pytest

from eyebench.study.numbers import (
    MAX_NUMBERS,
    MISSING,
    Finding,
    count_numbers,
    fmt_number,
    fmt_percent,
    fmt_quantity,
    fmt_ratio,
    fmt_x,
)


@pytest.mark.parametrize(
    ("value", "text"),
    [
        (1654.3, "1650"),  # the 1.65e+03 px: positional, 3 significant digits
        (0.0726, "0.0726"),
        (0.5, "0.5"),  # trailing zeros dropped
        (99.96, "100"),  # rounding carries into a new digit
        (123456.0, "123000"),
        (-3.456, "−3.46"),
        (0.0, "0"),
        (1.2e-12, "1.2 × 10⁻¹²"),  # outside [SMALL, LARGE): a power of ten, never 'e-12'
        (12345678.0, "1.23 × 10⁷"),
        (0.00099996, "0.001"),  # rounds into the positional range
        (float("nan"), MISSING),
        (float("inf"), MISSING),
    ],
)
def test_fmt_number_follows_the_single_rule(value, text):
    assert fmt_number(value) == text


def test_a_quantity_always_has_a_unit_and_its_interval_before_it():
    assert fmt_quantity(0.41234, "mm", 0.39812, 0.4271) == "0.412 [0.398, 0.427] mm"
    assert fmt_quantity(1654.3, "px") == "1650 px"
    assert fmt_ratio(3.21) == "3.21 times"
    assert fmt_percent(0.25) == "25 %"
    assert fmt_x(0.5, "1") == "0.5"  # k1 is dimensionless
    assert fmt_x(20.0, "count") == "20 points"
    with pytest.raises(ValueError, match="unit: expected one of"):
        fmt_quantity(1.0, "")
    with pytest.raises(ValueError, match="both bounds"):
        fmt_quantity(1.0, "mm", lo=0.5)
    assert fmt_quantity(float("nan"), "mm") == MISSING


@pytest.mark.parametrize(
    ("text", "n"),
    [
        ("The printed formulas (2-2)-(2-8) are wrong (E8).", 0),
        ("Section §3.2 with a34 = 1 and ψ = 0 in 3D, cv2 and k1.", 0),
        ("It gives 0.412 [0.398, 0.427] mm, 3.2 times the bound.", 2),
        ("At 0.5 px: 1.2 × 10⁻¹² mm, 25 % failed, 1650 px.", 4),
        ("At −1000 mm depth.", 1),
    ],
)
def test_count_numbers_counts_quantities_not_references(text, n):
    assert count_numbers(text) == n


def test_a_finding_with_more_than_three_numbers_is_refused():
    ok = Finding("At 0.5 px the error is 0.412 [0.398, 0.427] mm, 1.01 times the bound.")
    assert count_numbers(ok.text) == MAX_NUMBERS
    with pytest.raises(ValueError, match="at most 3 numbers, this one 4"):
        Finding("At 0.5 px the error is 0.412 mm, 1.01 times the bound (0.408 mm).")
    assert Finding("x is 1 mm.", "tables/dlt.csv").rst() == "x is 1 mm. (table ``tables/dlt.csv``)"
