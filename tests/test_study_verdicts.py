"""Verdicts on small hand-made summary tables whose verdicts are known by construction."""

import numpy as np
import pandas as pd
import pytest

from eyebench.study import verdicts
from eyebench.study.aggregate import SUMMARY_COLUMNS
from eyebench.study.numbers import MISSING
from eyebench.study.verdicts import CLAIMS, THRESHOLDS, Ratio, verdict_table

HEAD = {
    "eye_in_hand": {"sweep": "sigma_px", "x": 0.5},
    "dlt": {"sweep": "n_points", "x": 20.0},
    "locate": {"sweep": "sigma_px", "x": 0.5},
    "triangulation": {"sweep": "sigma_px", "x": 0.5},
}


def row(study, sweep, x, method, variant, rmse, metric="err3d_mm", fail=0.0, rel=0.02):
    """One summary row; the RMSE interval is +-rel (a tight, hand-chosen interval)."""
    r = dict.fromkeys(SUMMARY_COLUMNS, np.nan)
    r.update(
        study=study, sweep=sweep, x=float(x), method=method, variant=variant, metric=metric,
        n=100, n_failed=int(100 * fail), failure_rate=fail, rmse=rmse,
        rmse_lo=rmse * (1 - rel), rmse_hi=rmse * (1 + rel), top_reason="",
    )  # fmt: skip
    return r


def eye_in_hand(psi_ratio):
    """corrected 1 mm everywhere; psi = 0 variant psi_ratio(psi) mm on the psi sweep, and
    psi_ratio(5) at the nominal sigma (nominal psi 5 deg); printed 500 mm but exact at lens 0."""
    rows = []
    for sweep, x in [("sigma_px", 0.5), ("psi_deg", 0.0), ("psi_deg", 5.0), ("psi_deg", 10.0)]:
        psi = 5.0 if sweep == "sigma_px" else x
        rows += [
            row("eye_in_hand", sweep, x, "paper", "corrected", 1.0),
            row("eye_in_hand", sweep, x, "paper", "corrected_psi0", psi_ratio(psi)),
            row("eye_in_hand", sweep, x, "paper", "printed", 500.0),
        ]
    for x, printed in [(0.0, 1.0), (100.0, 50.0), (1000.0, 500.0)]:
        rows += [
            row("eye_in_hand", "lens_distance_mm", x, "paper", "corrected", 1.0),
            row("eye_in_hand", "lens_distance_mm", x, "paper", "printed", printed),
        ]
    return pd.DataFrame(rows)


def by_claim(table):
    return table.set_index("claim")


def test_psi_zero_is_wrong_when_a_roll_costs_more_than_twice_and_holds_only_at_zero():
    t = by_claim(verdict_table([eye_in_hand(lambda psi: 1.0 + psi)], HEAD))
    r = t.loc["psi_zero"]
    assert r["verdict"] == "wrong"
    assert r["synthetic_value"] == pytest.approx(6.0)  # (1 + 5) / 1 at the nominal roll
    assert r["synthetic_lo"] == pytest.approx(6.0 * 0.98 / 1.02)  # the conservative interval
    assert r["condition"] == "only at ψ = 0 deg"
    assert "PSI_ZERO_WRONG_RATIO" in r["threshold"] and "2 times" in r["threshold"]
    assert r["real"] == MISSING and "no real-data table" in r["basis"]
    p = t.loc["printed_backprojection"]
    assert p["verdict"] == "wrong" and p["condition"] == "only at lens distance = 0 mm"


def test_psi_zero_holds_when_it_costs_nothing_anywhere():
    t = by_claim(verdict_table([eye_in_hand(lambda psi: 1.0)], HEAD))
    assert t.loc["psi_zero", "verdict"] == "holds"
    assert t.loc["psi_zero", "condition"] == ""
    assert t.loc["psi_zero", "synthetic"] == "1 [0.961, 1.04] times"


def test_between_the_thresholds_it_holds_with_a_condition_decided_at_the_worst_point():
    # 7.5 % at the nominal roll (holds there), 30 % at 10 deg: neither holds nor wrong
    t = by_claim(verdict_table([eye_in_hand(lambda psi: 1.0 + 0.003 * psi**2)], HEAD))
    r = t.loc["psi_zero"]
    assert r["verdict"] == "holds with a condition"
    assert r["synthetic_value"] == pytest.approx(1.3)  # the worst sweep point, psi = 10
    assert r["number"].endswith("at camera roll psi = 10 deg")
    assert r["condition"] == "for ψ from 0 deg to 5 deg"


def test_failures_beyond_the_threshold_make_a_condition():
    rows = []
    for x, fail in [(-10.0, 0.0), (0.0, 0.6), (10.0, 0.0), (1000.0, 0.0)]:
        rows += [
            row("dlt", "origin_depth_mm", x, "paper", "", 1.0, "reproj_px", fail),
            row("dlt", "origin_depth_mm", x, "normalized", "", 1.0, "reproj_px"),
        ]
    rows += [
        row("dlt", "n_points", 20.0, "paper", "", 1.0, "reproj_px"),
        row("dlt", "n_points", 20.0, "normalized", "", 1.0, "reproj_px"),
    ]
    r = by_claim(verdict_table([pd.DataFrame(rows)], HEAD)).loc["dlt_a34"]
    assert r["verdict"] == "holds with a condition"
    assert r["condition"] == "except at origin depth = 0 mm"
    assert r["synthetic"].endswith("60 % failed")


def test_exact_reference_gives_an_infinite_ratio_not_a_division_error():
    a = pd.Series(row("x", "s", 0.0, "paper", "", 2.0))
    b = pd.Series(row("x", "s", 0.0, "optimal", "", 0.0))
    assert verdicts._ratio(a, b).value == np.inf
    b2 = pd.Series(row("x", "s", 0.0, "optimal", "", 0.0))
    a2 = pd.Series(row("x", "s", 0.0, "paper", "", 0.0))
    r = verdicts._ratio(a2, b2)
    assert (r.value, r.lo, r.hi) == (1.0, 1.0, 1.0)


def test_every_rule_has_its_thresholds_as_module_constants():
    """A verdict without its threshold is refused: every claim's rule is registered with
    the names of the constants it decides by, and those constants exist and are numbers."""
    for claim in CLAIMS:
        if claim.rule is None:
            assert claim.basis and claim.basis_threshold and claim.basis_verdict, claim.key
            continue
        names = THRESHOLDS[claim.rule]
        assert len(names) == 3, claim.key
        for name in names:
            assert isinstance(getattr(verdicts, name), float), (claim.key, name)
            assert name in verdicts.threshold_text(claim.rule)

    def unregistered(nominal, sweep):
        return verdicts.ratio_rule(nominal, sweep, 1.1, 2.0, "x", "mm")

    with pytest.raises(KeyError, match="no thresholds registered"):
        verdicts.threshold_text(unregistered)


def test_every_claim_of_the_brief_has_a_row_with_a_verdict_and_a_figure_or_basis():
    t = verdict_table([eye_in_hand(lambda psi: 1.0)], HEAD)
    assert list(t["claim"]) == [c.key for c in CLAIMS]
    assert set(t["verdict"]) <= {*verdicts.VERDICTS, "not measured"}
    measured = t[t["claim"].isin(["psi_zero", "printed_backprojection"])]
    assert (measured["figure"] != "").all()
    # studies absent from the tables are said to be not measured, with their thresholds
    assert (t.set_index("claim").loc["two_view_least_squares", "verdict"]) == "not measured"


def test_a_real_table_gives_the_second_number():
    """Labels of the real eye-in-hand table (issue 11): psi = 0 is read on undistorted pixels,
    the printed formula in the robot base frame, the zero case in the board frame."""
    real = pd.DataFrame(
        [
            {"dataset": "kuka", "handeye": "PARK", "variant": v, "metric": "loo_err_mm",
             "n": 30, "n_failed": 0, "rmse": r, "rmse_lo": r * 0.9, "rmse_hi": r * 1.1}
            for v, r in [("paper/corrected", 2.0), ("paper/corrected_undistorted", 1.0),
                         ("paper/corrected_psi0_undistorted", 4.0),
                         ("paper/printed_robot_base", 400.0), ("paper/printed", 100.0)]
        ]
    )  # fmt: skip
    other = real.assign(handeye="TSAI", rmse=1.0)  # another hand-eye method: not read
    tables = {"real_eye_in_hand": pd.concat([other, real])}
    t = by_claim(verdict_table([eye_in_hand(lambda psi: 1.0 + psi)], HEAD, tables))
    assert t.loc["psi_zero", "real_value"] == pytest.approx(4.0)
    assert t.loc["psi_zero", "real"] == "4 [3.27, 4.89] times"
    assert t.loc["printed_backprojection", "real_value"] == pytest.approx(200.0)
    assert t.loc["zero_cases", "real_value"] == pytest.approx(50.0)
    assert "no real-data table" not in t.loc["psi_zero", "basis"]


def test_ratio_text_is_one_number_with_its_interval():
    assert Ratio(2.0, 1.5, 2.5).text() == "2 [1.5, 2.5] times"


def test_the_zero_cases_are_decided_by_their_map_against_the_nominal_corrected_error():
    zero = pd.DataFrame([{"plane": "z = 0", "n": 4, "rmse": 50.0}])
    t = by_claim(verdict_table([eye_in_hand(lambda psi: 1.0)], HEAD, {"zero_cases": zero}))
    r = t.loc["zero_cases"]
    assert r["verdict"] == "wrong"  # 50 mm of formula error against 1 mm from the noise
    assert r["synthetic_value"] == pytest.approx(50.0)
    assert r["synthetic_hi"] == pytest.approx(50.0 / 0.98)  # from the corrected RMSE's interval
    assert r["condition"] == "only for image points that lie on the plane"
    tiny = pd.DataFrame([{"plane": "z = 0", "n": 4, "rmse": 0.01}])
    t = by_claim(verdict_table([eye_in_hand(lambda psi: 1.0)], HEAD, {"zero_cases": tiny}))
    assert t.loc["zero_cases", "verdict"] == "holds"
    # without the map: not measured, and the row says why
    t = by_claim(verdict_table([eye_in_hand(lambda psi: 1.0)], HEAD))
    assert t.loc["zero_cases", "verdict"] == "not measured"
