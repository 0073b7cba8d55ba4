"""Every finding is one claim with at most three numbers, whatever the tables hold.

The findings are built from hand-made summary tables that have every row the builders read
(every method, metric and sweep point of ``configs/smoke.yaml``) with random RMSEs, so that no
table value can make a sentence longer; :class:`eyebench.study.numbers.Finding` refuses a
sentence with more than three numbers, so building them is the test.
"""

import numpy as np
import pandas as pd
import pytest
import yaml

from eyebench.study.aggregate import SUMMARY_COLUMNS
from eyebench.study.findings import findings_rst
from eyebench.study.numbers import MAX_NUMBERS, count_numbers
from eyebench.study.tidy import write_checksum, write_csv

METRICS = {
    "eye_in_hand": ("err3d_mm", "err3d_spatial_mm"),
    "dlt": ("reproj_px", "err3d_mm"),
    "locate": ("err3d_mm",),
    "triangulation": ("err3d_mm",),
}
LABELS = {
    "eye_in_hand": ("paper/printed", "paper/corrected", "paper/corrected_psi0", "opencv", "crlb"),
    "dlt": ("paper", "normalized", "gold", "opencv", "crlb"),
    "locate": ("paper", "gold", "true", "crlb"),
    "triangulation": ("paper", "opencv", "midpoint", "optimal", "crlb"),
}


def summary(study, sweeps, rng):
    rows = []
    for sweep, xs in sweeps.items():
        for x in xs:
            for label in LABELS[study]:
                method, _, variant = label.partition("/")
                for metric in METRICS[study]:
                    rmse = float(rng.lognormal(0.0, 2.0))
                    r = dict.fromkeys(SUMMARY_COLUMNS, np.nan)
                    r.update(
                        study=study, sweep=sweep, x=float(x), method=method, variant=variant,
                        metric=metric, n=20, n_failed=0, failure_rate=float(rng.uniform(0, 0.3)),
                        rmse=rmse, rmse_lo=0.9 * rmse, rmse_hi=1.1 * rmse, top_reason="",
                    )  # fmt: skip
                    rows.append(r)
    return pd.DataFrame(rows)


def handeye_summary(sweeps, rng):
    """Hand-eye summary rows: per method its errors, the calibration rows, the budget sweep."""
    from eyebench.handeye import METHODS

    rows = []

    def add(sweep, x, method, variant, metric):
        v = float(rng.lognormal(0.0, 1.5))
        r = dict.fromkeys(SUMMARY_COLUMNS, np.nan)
        r.update(
            study="handeye", sweep=sweep, x=float(x), method=method, variant=variant,
            metric=metric, n=4, n_failed=0, failure_rate=float(rng.choice([0.0, 0.25, 1.0])),
            rmse=v, rmse_lo=0.9 * v, rmse_hi=1.1 * v, median=v, top_reason="",
        )  # fmt: skip
        rows.append(r)

    for sweep, xs in sweeps.items():
        for x in xs:
            for m in (*METHODS, "oracle"):
                add(sweep, x, m, "", "he_rot_deg")
                add(sweep, x, m, "", "he_trans_mm")
                if sweep == "budget":
                    add(sweep, x, m, "all_noise", "budget_mm")
                else:
                    add(sweep, x, m, "corrected", "seam_mm")
            add(sweep, x, "calibration", "", "calib_rms_px")
            add(sweep, x, "calibration", "", "rot_spread_deg")
    return pd.DataFrame(rows)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_no_finding_carries_more_than_three_numbers(tmp_path, seed):
    rng = np.random.default_rng(seed)
    smoke = yaml.safe_load(open("configs/smoke.yaml"))
    config = yaml.safe_load(open("configs/default.yaml"))
    paths = {}
    for study in METRICS:
        path = tmp_path / f"{study}.csv"
        write_csv(summary(study, smoke[study]["sweeps"], rng), path)
        write_checksum(path)
        paths[study] = path
    path = tmp_path / "handeye.csv"
    write_csv(handeye_summary(smoke["handeye"]["sweeps"], rng), path)
    write_checksum(path)
    paths["handeye"] = path
    psi_map = pd.DataFrame(
        {"psi_deg": np.repeat([5.0, 20.0], 4), "u": [0, 639, 0, 639] * 2,
         "v": [0, 0, 479, 479] * 2, "err_mm": rng.lognormal(0.0, 1.0, 8)}
    )  # fmt: skip
    text = findings_rst(paths, {}, config, strict=True)  # raises if one has more than three
    bullets = [ln[2:] for ln in text.splitlines() if ln.startswith("- ")]
    assert len(bullets) >= 30
    assert "Eye-in-hand end to end" in text  # the hand-eye section was built too
    assert all(count_numbers(b) <= MAX_NUMBERS for b in bullets)
    from eyebench.study.findings import _psi_map_findings

    assert all(count_numbers(f) <= MAX_NUMBERS for f in _psi_map_findings(psi_map))


def test_a_long_finding_raises_when_strict_and_warns_otherwise(capsys):
    from eyebench.study.findings import _bullet

    long = "It is 1 mm, 2 mm, 3 mm and 4 mm."
    with pytest.raises(ValueError, match="at most 3 numbers, this one 4"):
        _bullet(long, strict=True)
    assert _bullet(long, strict=False) == long
    assert "WARNING a finding carries at most 3 numbers" in capsys.readouterr().err


@pytest.mark.parametrize(("ratios", "where"), [((1.0, 5.0), "only at ψ = 0 deg"),
                                               ((1.0, 1.05, 5.0), "up to ψ = 5 deg")])  # fmt: skip
def test_the_psi_zero_sentence_names_the_rolls_where_it_holds(ratios, where):
    """``up to ψ = 0 deg`` would read as a range: with one roll it holds at, it says 'only'."""
    from eyebench.study.findings import FindingsInput, Table, eye_in_hand_findings

    xs = [0.0, 5.0, 20.0][: len(ratios)] if len(ratios) == 3 else [0.0, 10.0]
    sweeps = {**yaml.safe_load(open("configs/smoke.yaml"))["eye_in_hand"]["sweeps"], "psi_deg": xs}
    df = summary("eye_in_hand", sweeps, np.random.default_rng(0))
    full = (df["variant"] == "corrected") & (df["metric"] == "err3d_mm")
    psi0 = (df["variant"] == "corrected_psi0") & (df["metric"] == "err3d_mm")
    for x, ratio in zip(xs, ratios, strict=True):
        at_x = (df["sweep"] == "psi_deg") & (df["x"] == x)
        base = float(df.loc[full & at_x, "rmse"].iloc[0])
        df.loc[psi0 & at_x, "rmse"] = ratio * base
    config = yaml.safe_load(open("configs/default.yaml"))
    text = " ".join(eye_in_hand_findings(FindingsInput(Table(df), config["eye_in_hand"])))
    assert f"stays within 1.1 times the full chain's {where}." in text
