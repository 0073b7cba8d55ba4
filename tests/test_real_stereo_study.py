"""The real_stereo table study (eyebench.study.real_fixed): the files its job writes, its figure
and its findings, on a synthetic stereo set written as a corners file."""

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
from test_real_stereo import DIST, synthetic_pairs, write_corners

from eyebench.real.stereo import STEREO_CAMERAS, STEREO_METRICS, STEREO_TRIANGULATORS
from eyebench.study.numbers import MAX_NUMBERS, count_numbers, fmt_quantity, fmt_ratio
from eyebench.study.real_fixed import real_stereo_findings, run_stereo_table
from eyebench.study.tidy import verify_checksum

CONFIG = {"bootstrap": {"n_resamples": 50, "level": 0.9}}


def outputs(root: Path) -> dict[str, str]:
    return {
        "csv": str(root / "tables/real_stereo.csv"),
        "parquet": str(root / "tables/real_stereo.parquet"),
        "html": str(root / "tables/real_stereo.html"),
        "provenance": str(root / "tables/real_stereo.provenance.json"),
        "tidy": str(root / "tidy/real_stereo.parquet"),
        "tidy_csv": str(root / "tidy/real_stereo.csv"),
        "figure": str(root / "figures/real_stereo/pairs.png"),
    }


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    root = tmp_path_factory.mktemp("real_stereo")
    left, right = synthetic_pairs(np.random.default_rng(21), n_pairs=6, dist=DIST)
    directory = write_corners(root / "pairs", left, right)
    out = outputs(root / "results")
    run_stereo_table({}, out, {**CONFIG, "real_data": {"stereo": [str(directory)]}})
    return out


def test_job_writes_every_output_with_checksums(written):
    for path in written.values():
        assert Path(path).is_file(), path
    for key in ("csv", "parquet", "tidy"):
        verify_checksum(written[key])
    assert Path(written["figure"]).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    summary = pd.read_csv(written["csv"])
    expected = {
        (m, v, k) for m in STEREO_TRIANGULATORS for v in STEREO_CAMERAS for k in STEREO_METRICS
    }
    assert set(zip(summary.method, summary.variant, summary.metric, strict=True)) == expected
    assert (summary["n_pairs"] == 6).all()
    assert set(summary["unit"]) == {"mm", "px"}


def test_findings_compare_the_paper_pipeline_with_opencv(written):
    table = pd.read_csv(written["csv"])
    text = real_stereo_findings(SimpleNamespace(tables={"real_stereo": table}))
    assert len(text) == 3 and "synthetic_stereo" in text[0]
    # distorted exact corners: OpenCV's pipeline and the paper's on undistorted pixels are
    # exact (rounding), the paper's on raw pixels is not
    assert "the paper's triangulation is as accurate as the optimal one" in text[0]
    assert "as accurate as OpenCV's pipeline" in text[2]
    paper = table.query("method == 'paper_3_2' and variant == 'paper_dlt' and metric == 'grid_fit'")
    r = paper.iloc[0]
    unit = "squares" if r["unit"] == "square" else r["unit"]
    assert fmt_quantity(r["rmse"], unit, r["rmse_lo"], r["rmse_hi"]) in text[1]


def test_stereo_findings_carry_at_most_three_numbers_in_the_one_format(written):
    """Issue 15: one claim, at most three numbers, each by numbers.py's rule with its unit."""
    table = pd.read_csv(written["csv"])
    text = real_stereo_findings(SimpleNamespace(tables={"real_stereo": table}))
    assert all(count_numbers(f) <= MAX_NUMBERS for f in text), text
    opt = "method == 'optimal' and variant == 'stereo_calibrate' and metric == 'grid_fit'"
    cv = table.query(opt)
    paper = table.query("method == 'paper_3_2' and variant == 'paper_dlt' and metric == 'grid_fit'")
    assert fmt_ratio(paper["rmse"].iloc[0] / cv["rmse"].iloc[0]) in text[1]
    assert not any("e+" in f or "e-0" in f for f in text)  # no other number format


def test_bad_data_stops_the_job_before_anything_is_written(tmp_path):
    left, right = synthetic_pairs(np.random.default_rng(22), n_pairs=3)
    directory = write_corners(tmp_path / "pairs", left, right)
    csv = directory / "corners.csv"
    csv.write_text(csv.read_text().replace("p01,right,5,", "p01,right,x,", 1))
    out = outputs(tmp_path / "results")
    with pytest.raises(ValueError, match=r"corners\.csv: line \d+: 'corner' is 'x', not finite"):
        run_stereo_table({}, out, {**CONFIG, "real_data": {"stereo": [str(directory)]}})
    assert not any(Path(p).exists() for p in out.values())
