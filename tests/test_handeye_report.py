"""Tests of the handeye study's report products: method summary, findings, budget, figures.

They read the study's summary table (the bootstrap summary of every study) and its budget
table, as the workflow does.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from eyebench.handeye import METHODS, budget_table
from eyebench.study import handeye as he_study
from eyebench.study.aggregate import summarize_tidy
from eyebench.study.budget import budget_tables
from eyebench.study.figures import handeye_figures
from eyebench.study.findings import (
    _jitter_lines,
    _which_method_lines,
    handeye_lines,
    handeye_method_summary,
)
from eyebench.study.seeds import job_seed
from eyebench.study.tidy import write_checksum, write_csv, write_tidy

SECTION = {
    "trials": 3,
    "chunks": 1,
    "board_rows": 8,
    "board_cols": 11,
    "square_mm": 8.0,
    "board_center_mm": [450.0, -150.0, -200.0],
    "view_distance_mm": 450.0,
    "n_meas_poses": 1,
    "n_points": 8,
    "distortion": "k1k2",
    "rms_factor": 2.0,
    "max_f_deviation": 0.2,
    "nominal": {
        "calib_sigma_px": 0.2,
        "meas_sigma_px": 0.5,
        "joint_sigma_deg": 0.01,
        "n_poses": 8.0,
        "rot_spread_deg": 30.0,
        "jitter_mm": 30.0,
        "known_error_mm": 0.2,
        "psi_deg": 5.0,
    },
    "sweeps": {
        "rot_spread_deg": [5.0, 30.0],
        "jitter_mm": [0.0],
        "n_poses": [3.0, 10.0],
        "budget": [0.0],
    },
}


@pytest.fixture(scope="module")
def tidy() -> pd.DataFrame:
    frames = []
    for sweep, values in SECTION["sweeps"].items():
        for x in values:
            rng = np.random.default_rng(job_seed(1, "handeye", sweep, x, 0))
            frames.append(he_study.run_chunk(SECTION, sweep, x, 0, SECTION["trials"], rng))
    return pd.concat(frames, ignore_index=True)


@pytest.fixture(scope="module")
def summary(tidy) -> pd.DataFrame:
    return summarize_tidy(tidy, 20, 0.95, 1)


def findings_lines(tidy, summary, nominal):
    budget = budget_table(tidy) if "budget" in set(tidy["sweep"]) else None
    return handeye_lines(summary, nominal, budget)


def test_method_summary_counts_failures_and_takes_medians(tidy, summary):
    s = handeye_method_summary(summary)
    assert set(s["method"]) == set(METHODS)
    assert (s["n"] == SECTION["trials"]).all()
    tsai = s[(s["sweep"] == "rot_spread_deg") & (s["method"] == "TSAI")].set_index("x")
    # 5 degrees of rotation spread: TSAI's identity in every trial, detected
    assert tsai.loc[5.0, "failure_rate"] == 1.0
    assert "R = I, t = 0" in tsai.loc[5.0, "top_reason"]
    assert np.isnan(tsai.loc[5.0, "he_rot_deg"])
    park = tidy[
        (tidy["sweep"] == "rot_spread_deg")
        & (tidy["x"] == 30.0)
        & (tidy["method"] == "PARK")
        & (tidy["metric"] == "he_rot_deg")
    ]
    row = s[(s["sweep"] == "rot_spread_deg") & (s["x"] == 30.0) & (s["method"] == "PARK")]
    assert row["he_rot_deg"].iloc[0] == pytest.approx(park["value"].median(), rel=1e-12)
    # the budget sweep has a seam error too (its all-noise corrected configuration)
    assert np.isfinite(s.loc[s["sweep"] == "budget", "seam_mm"]).all()


def test_findings_name_the_methods_and_numbers(tidy, summary):
    lines = findings_lines(tidy, summary, SECTION["nominal"])
    text = "\n".join(lines)
    for method in METHODS:
        assert method in text
    assert "R = I, t = 0" in text
    assert "Error budget (PARK" in text and "Which method" in text
    assert not any("nan" in line for line in lines)


def test_report_files(tidy, summary, tmp_path):
    path = tmp_path / "handeye.parquet"
    write_tidy(tidy, path, sidecar=False)
    table = budget_tables(path, tmp_path / "b.csv", tmp_path / "b.html", tmp_path / "b.png")
    assert set(table["budget"]) == {"paper", "noise", "psi0"}
    back = pd.read_csv(tmp_path / "b.csv")
    assert len(back) == len(table)
    assert "<table" in (tmp_path / "b.html").read_text()
    assert (tmp_path / "b.png").read_bytes()[:4] == b"\x89PNG"
    csv = tmp_path / "handeye.csv"
    write_csv(summary, csv)
    write_checksum(csv)
    handeye_figures(csv, list(SECTION["sweeps"]), tmp_path / "figs")
    assert sorted(p.name for p in (tmp_path / "figs").iterdir()) == [
        "jitter_mm.png",
        "n_poses.png",
        "rot_spread_deg.png",
    ]


def test_which_method_is_computed_from_the_summary():
    """The ranking, the ratios and the failure-free spreads come from the numbers, not text."""
    nom = pd.DataFrame(
        {"seam_mm": [0.5, 0.25, 1.0, 0.3], "failure_rate": [0.0, 0.0, 0.0, 0.5]},
        index=pd.Index(["PARK", "SHAH", "LI", "TSAI"], name="method"),
    )
    rows = []
    for m, rates in {"PARK": [0.0, 0.0, 0.0], "SHAH": [0.2, 0.0, 0.0], "TSAI": [1.0, 0.5, 0.0],
                     "LI": [1.0, 1.0, 1.0]}.items():  # fmt: skip
        rows += [
            {"sweep": "rot_spread_deg", "x": x, "method": m, "failure_rate": r}
            for x, r in zip([1.0, 5.0, 30.0], rates, strict=True)
        ]
    (text,) = _which_method_lines(nom, pd.DataFrame(rows))
    assert text == (
        "Which method: at the nominal condition the median seam error (corrected formula, every "
        "noise on) is SHAH 0.25 mm (1.00x), PARK 0.5 mm (2.00x), LI 1 mm (4.00x), relative to "
        "the best, SHAH (left out, failing in 5 % of the trials or more: TSAI 50 %). Over the "
        "rotation-spread sweep, no trial failed for PARK from 1 deg on, "
        "SHAH from 5 deg on, TSAI from 30 deg on; LI failed at every spread."
    )


def test_the_jitter_finding_names_the_methods_that_break_down_from_the_numbers():
    rows = []
    for x, errs in {0.0: [1.0, 1.2, 50.0, 80.0], 30.0: [1.0, 1.1, 2.0, 40.0]}.items():
        for m, e in zip(["PARK", "SHAH", "ANDREFF", "LI"], errs, strict=True):
            rows.append({"sweep": "jitter_mm", "x": x, "method": m, "he_trans_mm": e})
    (text,) = _jitter_lines(pd.DataFrame(rows))
    assert text.endswith(
        "PARK 1 mm, SHAH 1.2 mm, ANDREFF 50 mm, LI 80 mm: ANDREFF, LI break down (more than ten "
        "times the best method's error); shifting the views by up to 30 mm brings ANDREFF back "
        "within three times the best."
    )
    calm = pd.DataFrame(rows)
    calm["he_trans_mm"] = 1.0
    assert _jitter_lines(calm)[0].endswith(": no method breaks down.")


def test_the_report_copes_with_a_method_subset(tidy, tmp_path):
    """Rows of a few methods only (config handeye.methods): findings, budget and figures."""
    part = tidy[tidy["method"].isin(["SHAH", "LI", "oracle", "calibration"])]
    part_summary = summarize_tidy(part, 20, 0.95, 1)
    lines = findings_lines(part, part_summary, SECTION["nominal"])
    text = "\n".join(lines)
    assert "SHAH" in text and "PARK" not in text and "TSAI" not in text
    assert not any("nan" in line for line in lines)
    path = tmp_path / "handeye.parquet"
    write_tidy(part, path, sidecar=False)
    table = budget_tables(path, tmp_path / "b.csv", tmp_path / "b.html", tmp_path / "b.png")
    assert set(table["method"]) == {"SHAH", "LI", "oracle"}
    csv = tmp_path / "handeye.csv"
    write_csv(part_summary, csv)
    write_checksum(csv)
    handeye_figures(csv, list(SECTION["sweeps"]), tmp_path / "figs")
    assert len(list((tmp_path / "figs").iterdir())) == 3
