"""Summaries of tidy tables: grouping, failures, efficiency against the bound pseudo-method."""

import numpy as np
import pandas as pd
import pytest

from eyebench.study import plan
from eyebench.study._common import Rows
from eyebench.study.aggregate import (
    SUMMARY_COLUMNS,
    merge_chunks,
    readable,
    study_tables,
    summarize_tidy,
)
from eyebench.study.tidy import (
    checksum_problem,
    config_hash,
    config_scope,
    read_provenance,
    write_checksum,
    write_csv,
    write_tidy,
)


def _tidy(x, chunk, first, values_paper, values_bound):
    rows = Rows("triangulation", "sigma_px", x, chunk, first)
    v = np.asarray(values_paper, float)
    rows.add("paper", "", "err3d_mm", v, ~np.isfinite(v), "parallel rays")
    rows.add("crlb", "", "err3d_mm", values_bound)
    return rows.frame()


def test_efficiency_and_failures():
    df = _tidy(0.5, 0, 0, [2.0, 2.0, np.nan, 2.0], [1.0, 1.0, 1.0, 1.0])
    s = summarize_tidy(df, n_boot=50, level=0.95, base_seed=1)
    assert list(s.columns) == SUMMARY_COLUMNS
    paper = s[s["method"] == "paper"].iloc[0]
    assert paper["rmse"] == pytest.approx(2.0, rel=1e-15)
    assert paper["failure_rate"] == 0.25 and paper["top_reason"] == "parallel rays"
    assert paper["crlb_rmse"] == pytest.approx(1.0, rel=1e-15)
    assert paper["efficiency"] == pytest.approx(2.0, rel=1e-15)
    assert np.isnan(s[s["method"] == "crlb"].iloc[0]["efficiency"])
    assert len(readable(s)) == 2


def test_summary_is_deterministic():
    rng = np.random.default_rng(0)
    df = _tidy(0.5, 0, 0, rng.random(30), np.ones(30))
    a = summarize_tidy(df, 100, 0.95, 3)
    b = summarize_tidy(df, 100, 0.95, 3)
    pd.testing.assert_frame_equal(a, b)


def test_merge_chunks_concatenates_and_rejects_duplicates(tmp_path):
    a = _tidy(0.5, 0, 0, [1.0, 2.0], [1.0, 1.0])
    b = _tidy(0.5, 1, 2, [3.0, 4.0], [1.0, 1.0])
    write_tidy(a, tmp_path / "a.parquet", sidecar=False)
    write_tidy(b, tmp_path / "b.parquet", sidecar=False)
    merged = merge_chunks(
        [tmp_path / "b.parquet", tmp_path / "a.parquet"], tmp_path / "m.parquet", tmp_path / "m.csv"
    )
    paper = merged[merged["method"] == "paper"]
    assert paper["trial"].tolist() == [0, 1, 2, 3]
    assert (tmp_path / "m.provenance.json").exists()
    with pytest.raises(ValueError, match="duplicated"):
        merge_chunks(
            [tmp_path / "a.parquet", tmp_path / "a.parquet"],
            tmp_path / "d.parquet",
            tmp_path / "d.csv",
        )


def _chunks(tmp_path, config=None):
    a = _tidy(0.5, 0, 0, [1.0, 2.0], [1.0, 1.0])
    b = _tidy(0.5, 1, 2, [3.0, 4.0], [1.0, 1.0])
    paths = [tmp_path / "a.parquet", tmp_path / "b.parquet"]
    scope = None if config is None else config_scope(config, "triangulation")
    code = plan.chunk_code_modules("triangulation")  # as the job runner writes them
    for df, path in zip([a, b], paths, strict=True):
        write_tidy(df, path, config=scope, sidecar=False, code=code)
    return paths


@pytest.mark.parametrize("damage", ["truncated", "flipped"])
def test_merge_refuses_a_damaged_chunk_naming_it(tmp_path, damage):
    paths = _chunks(tmp_path)
    data = bytearray(paths[1].read_bytes())
    if damage == "truncated":
        data = data[: len(data) // 2]
    else:
        data[len(data) // 2] ^= 0x01
    paths[1].write_bytes(bytes(data))
    with pytest.raises(ValueError, match="b.parquet: checksum mismatch"):
        merge_chunks(paths, tmp_path / "m.parquet", tmp_path / "m.csv")
    assert not (tmp_path / "m.parquet").exists()


def test_merge_checks_the_config_and_keeps_the_chunks_provenance(tmp_path):
    config = {"base_seed": 1, "bootstrap": {"n_resamples": 10, "level": 0.9}}
    config["triangulation"] = {"trials": 4, "chunks": 2}
    paths = _chunks(tmp_path, config)
    out = tmp_path / "m.parquet"
    merge_chunks(paths, out, tmp_path / "m.csv", config=config)
    assert read_provenance(out) == read_provenance(paths[0])
    assert checksum_problem(out) is None
    # another study's edit is not another config for these chunks
    merge_chunks(paths, out, tmp_path / "m.csv", config={**config, "dlt": {"trials": 9}})
    edited = {**config, "triangulation": {"trials": 4, "chunks": 1}}
    with pytest.raises(ValueError, match="a.parquet: provenance field config_sha256"):
        merge_chunks(paths, tmp_path / "n.parquet", tmp_path / "n.csv", config=edited)
    # the summary refuses a tidy table of another config and hashes the scope with bootstrap
    with pytest.raises(ValueError, match="m.parquet: provenance field config_sha256"):
        study_tables(out, tmp_path / "s.csv", tmp_path / "s.parquet", tmp_path / "s.html", edited)
    study_tables(out, tmp_path / "s.csv", tmp_path / "s.parquet", tmp_path / "s.html", config)
    prov = read_provenance(tmp_path / "s.parquet")
    assert prov["config_sha256"] == config_hash(
        config_scope(config, "triangulation", bootstrap=True)
    )


# ---- findings with a method subset (config ``<study>.methods``) ----------------------------------


def _triangulation_summary(tmp_path, methods=None):
    """Summary table of a 3-trial triangulation run at the nominal sigma."""
    import copy

    import yaml

    from eyebench.study.aggregate import summarize_tidy
    from eyebench.study.runner import run_job

    config = yaml.safe_load(open("configs/default.yaml"))
    section = copy.deepcopy(config["triangulation"])
    if methods is not None:
        section["methods"] = methods
        config["triangulation"] = section
    df = run_job("triangulation", "sigma_px", 0.5, 0, 3, np.random.default_rng(1), section)
    path = tmp_path / "triangulation.csv"
    write_csv(summarize_tidy(df, 50, 0.95, 1), path)
    write_checksum(path)
    return path, config


def test_findings_of_all_methods_are_generated(tmp_path):
    from eyebench.study.findings import findings_rst

    path, config = _triangulation_summary(tmp_path)
    text = findings_rst({"triangulation": path}, {}, config)
    assert "At the nominal condition (pixel noise sigma = 0.5 px) the paper's least squares" in text
    assert "Not generated" not in text


def test_findings_say_which_methods_a_subset_leaves_out(tmp_path):
    from eyebench.study.findings import findings_rst

    path, config = _triangulation_summary(tmp_path, ["paper", "midpoint"])
    text = findings_rst({"triangulation": path}, {}, config)
    assert "Not generated: triangulation: no unique row sigma_px=0.5 crlb" in text
    assert "This config runs only paper, midpoint (``triangulation.methods``)" in text


def test_a_missing_row_without_a_method_subset_is_an_error(tmp_path):
    """With every method run, a missing row is a bug: it is not papered over."""
    from eyebench.study.findings import findings_rst

    path, config = _triangulation_summary(tmp_path, ["paper", "midpoint"])
    del config["triangulation"]["methods"]
    with pytest.raises(KeyError, match="crlb"):
        findings_rst({"triangulation": path}, {}, config)


def test_summary_tables_are_checksummed_and_verified_by_every_reader(tmp_path):
    """The summary CSV feeds the figures, findings and headline: a damaged one is refused."""
    from eyebench.study.aggregate import headline
    from eyebench.study.figures import read_summary

    path, config = _triangulation_summary(tmp_path)
    assert checksum_problem(path) is None
    read_summary(path)
    path.write_text(path.read_text()[:-40])  # truncated
    with pytest.raises(ValueError, match="triangulation.csv: checksum mismatch"):
        read_summary(path)
    with pytest.raises(ValueError, match="triangulation.csv: checksum mismatch"):
        headline([path], tmp_path / "h.csv", tmp_path / "h.html", config)
    assert not (tmp_path / "h.csv").exists()


def test_study_tables_write_checksums(tmp_path):
    config = {"base_seed": 1, "bootstrap": {"n_resamples": 10, "level": 0.9}}
    config["triangulation"] = {"trials": 4, "chunks": 2}
    paths = _chunks(tmp_path, config)
    merge_chunks(paths, tmp_path / "m.parquet", tmp_path / "m.csv", config=config)
    study_tables(
        tmp_path / "m.parquet",
        tmp_path / "s.csv",
        tmp_path / "s.parquet",
        tmp_path / "s.html",
        config,
    )
    assert checksum_problem(tmp_path / "s.csv") is None
    assert checksum_problem(tmp_path / "s.parquet") is None


def test_the_psi_map_finding_reads_where_the_error_lies_from_the_map():
    from eyebench.study.findings import _psi_map_findings
    from eyebench.study.psi_map import error_map

    def _psi_map_finding(m):  # the sentence that says where
        return _psi_map_findings(m)[-1]

    m = error_map({"grid_u": 9, "grid_v": 7, "psi_deg": [5.0, 20.0]})
    text = _psi_map_finding(m)
    top = m[m["psi_deg"] == 20.0]
    hi = top.loc[top["err_mm"].idxmax()]
    assert f"largest at ({hi['u']:.0f}, {hi['v']:.0f})" in text
    corner = hi["u"] in (top["u"].min(), top["u"].max()) and hi["v"] in (
        top["v"].min(),
        top["v"].max(),
    )
    assert text.endswith("an image corner.") == bool(corner)
    # moved off the corners, the same sentence must say so
    moved = m[
        ~(m["u"].isin([m["u"].min(), m["u"].max()]) & m["v"].isin([m["v"].min(), m["v"].max()]))
    ]
    moved = moved.copy()
    moved.loc[moved["psi_deg"] == 20.0, "err_mm"] = 0.0
    moved.loc[moved.index[moved["psi_deg"] == 20.0][5], "err_mm"] = 99.0
    assert _psi_map_finding(moved).endswith("not at an image corner.")
