"""The real_rig table study (eyebench.study.real_fixed): config directories, the files its job
writes, its figure and its findings, on a synthetic rig written in the shipped format."""

from importlib.resources import files
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
import scipy.io
from test_real_rig import DIST, synthetic

from eyebench.real.rig import RIG_METHODS, RIG_METRICS
from eyebench.study import registry
from eyebench.study.numbers import MAX_NUMBERS, count_numbers, fmt_quantity
from eyebench.study.real_fixed import data_dirs, real_rig_findings, run_rig_table
from eyebench.study.tidy import read_provenance, verify_checksum

OUTPUTS = ("csv", "parquet", "html", "provenance", "tidy", "tidy_csv", "figure")
CONFIG = {"bootstrap": {"n_resamples": 50, "level": 0.9}}


def outputs(root: Path) -> dict[str, str]:
    return {
        "csv": str(root / "tables/real_rig.csv"),
        "parquet": str(root / "tables/real_rig.parquet"),
        "html": str(root / "tables/real_rig.html"),
        "provenance": str(root / "tables/real_rig.provenance.json"),
        "tidy": str(root / "tidy/real_rig.parquet"),
        "tidy_csv": str(root / "tidy/real_rig.csv"),
        "figure": str(root / "figures/real_rig/folds.png"),
    }


def test_data_dirs_default_to_the_package_copy_and_resolve_relative_paths(tmp_path, monkeypatch):
    assert data_dirs({}, "rig") == [Path(str(files("eyebench") / "data" / "heikkila1997"))]
    monkeypatch.chdir(tmp_path)
    got = data_dirs({"real_data": {"rig": ["mine", str(tmp_path / "abs")]}}, "rig")
    assert got == [Path("mine"), tmp_path / "abs"]  # relative ones are read from the cwd


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    root = tmp_path_factory.mktemp("real_rig")
    data = synthetic(root, DIST)
    out = outputs(root / "results")
    run_rig_table({}, out, {**CONFIG, "real_data": {"rig": [str(data.directory)]}})
    return out


def test_job_writes_every_output_with_checksums_and_provenance(written):
    for key in OUTPUTS:
        assert Path(written[key]).is_file(), key
    for key in ("csv", "parquet", "tidy"):
        verify_checksum(written[key])
    prov = read_provenance(written["tidy"])
    assert "eyebench.study.real_fixed" in prov["code_modules"]
    assert Path(written["figure"]).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    summary = pd.read_csv(written["csv"])
    expected = {(m, v, k) for m, v in RIG_METHODS for k in RIG_METRICS}
    assert set(zip(summary.method, summary.variant, summary.metric, strict=True)) == expected
    assert (summary["dataset"] == "synthetic_rig").all() and (summary["n_folds"] == 5).all()
    tidy = pd.read_parquet(written["tidy"])
    assert len(tidy) == len(RIG_METHODS) * (5 + 2 * 512)


def test_findings_say_what_the_lens_model_adds(written):
    table = pd.read_csv(written["csv"])
    text = real_rig_findings(SimpleNamespace(tables={"real_rig": table}))
    assert len(text) == 3 and "synthetic_rig" in text[0]
    # the synthetic lens is exactly OpenCV's k1 k2: undistorted, the paper's DLT is exact, so
    # the lens model is all of its error and the findings say so
    assert "the missing lens model is most of the paper's real error" in text[1]
    assert "as accurate as OpenCV's" in text[2]
    raw = table.query("method == 'paper_dlt' and variant == 'raw' and metric == 'loc_err_mm'")
    r = raw.iloc[0]
    assert fmt_quantity(r["rmse"], "mm", r["rmse_lo"], r["rmse_hi"]) in text[1]


def test_rig_findings_carry_at_most_three_numbers_in_the_one_format(written):
    """Issue 15: one claim, at most three numbers, each by numbers.py's rule with its unit."""
    table = pd.read_csv(written["csv"])
    text = real_rig_findings(SimpleNamespace(tables={"real_rig": table}))
    assert all(count_numbers(f) <= MAX_NUMBERS for f in text), text
    stated = "method == 'paper_dlt' and variant == 'raw' and metric in ('reproj_px', 'loc_err_mm')"
    for row in table.query(stated).itertuples():
        unit = "squares" if row.unit == "square" else row.unit
        q = fmt_quantity(row.rmse, unit, row.rmse_lo, row.rmse_hi)
        assert q in "".join(text), (row.metric, q)
    assert not any("e+" in f or "e-0" in f for f in text)  # no other number format


def test_bad_data_stops_the_job_before_anything_is_written(tmp_path):
    data = synthetic(tmp_path)
    (data.directory / "dataset.yaml").write_text("name: broken\nkind: rig\n")
    out = outputs(tmp_path / "results")
    config = {**CONFIG, "real_data": {"rig": [str(data.directory)]}}
    with pytest.raises(ValueError, match=r"dataset\.yaml: key 'image_size' is missing"):
        run_rig_table({}, out, config)
    assert not any(Path(p).exists() for p in out.values())


def test_rig_figure_is_drawn_from_the_tidy_table_alone(tmp_path):
    from eyebench.study.real_fixed import rig_figure

    rng = np.random.default_rng(0)
    rows = [
        {
            "dataset": "d",
            "method": m,
            "variant": v,
            "fold": f,
            "metric": k,
            "value": rng.random(),
            "failed": False,
        }
        for m, v in RIG_METHODS
        for f in range(3)
        for k in ("reproj_px", "loc_err_mm")
    ]
    out = tmp_path / "f.png"
    rig_figure(pd.DataFrame(rows), out)
    assert out.stat().st_size > 10_000


def test_the_workflow_inputs_check_the_data_before_any_job(tmp_path):
    study = registry.study("real_rig")
    shipped = study.input_files({})
    assert sorted(Path(p).name for p in shipped) == ["README.md", "cademo.mat", "dataset.yaml"]
    data = synthetic(tmp_path)
    table = np.column_stack([data.points, data.uv])
    table[6, 4] = np.nan
    scipy.io.savemat(
        data.directory / "rig.mat",
        {"data3d": table, "snorm": scipy.io.loadmat(data.directory / "rig.mat")["snorm"]},
    )
    with pytest.raises(ValueError, match=r"rig\.mat: rig\.mat variable 'data3d', row 7: NaN"):
        study.input_files({"real_data": {"rig": [str(data.directory)]}})
    with pytest.raises(ValueError, match=r"nowhere: no such data set directory"):
        study.input_files({"real_data": {"rig": [str(tmp_path / "nowhere")]}})
    stereo = registry.study("real_stereo").input_files({})
    assert len([p for p in stereo if p.endswith(".jpg")]) == 26
