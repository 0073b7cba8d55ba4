"""Tidy tables: contract, atomic writes, provenance, failures kept as rows."""

import json

import numpy as np
import pandas as pd
import pytest

from eyebench.study._common import Rows, trial_rms
from eyebench.study.tidy import (
    COLUMNS,
    atomic_write,
    check_frame,
    read_provenance,
    read_tidy,
    sidecar_path,
    write_tidy,
)

CONFIG = {"base_seed": 1, "dlt": {"trials": 3}}


def _frame():
    rows = Rows("dlt", "sigma_px", 0.5, 1, first=10)
    rows.add("paper", "", "err3d_mm", [0.1, np.nan, 0.3], [False, True, False], "degenerate")
    rows.add("gold", "", "err3d_mm", [0.2, 0.2, 0.2])
    return rows.frame()


def test_failures_are_rows_with_nan_and_reason():
    df = _frame()
    assert list(df.columns) == list(COLUMNS)
    assert len(df) == 6
    bad = df[df["failed"]]
    assert (
        len(bad) == 1 and np.isnan(bad["value"].iloc[0]) and bad["reason"].iloc[0] == "degenerate"
    )
    assert (df.loc[~df["failed"], "reason"] == "").all()
    assert df["trial"].tolist() == [10, 11, 12, 10, 11, 12]


def test_write_read_round_trip_with_provenance(tmp_path):
    df = _frame()
    pq, csv = tmp_path / "t.parquet", tmp_path / "t.csv"
    write_tidy(df, pq, csv, config=CONFIG)
    back = read_tidy(pq)
    pd.testing.assert_frame_equal(back, df)
    prov = read_provenance(pq)
    assert prov["eyebench_version"] and len(prov["config_sha256"]) == 64
    assert prov["dependencies"]["numpy"] == np.__version__
    assert json.loads(sidecar_path(pq).read_text()) == prov
    from_csv = pd.read_csv(csv, keep_default_na=False, na_values=[""])
    assert np.allclose(from_csv["value"], df["value"], rtol=0, atol=0, equal_nan=True)
    assert from_csv["failed"].tolist() == df["failed"].tolist()


def test_config_hash_changes_with_config(tmp_path):
    write_tidy(_frame(), tmp_path / "a.parquet", config=CONFIG)
    write_tidy(_frame(), tmp_path / "b.parquet", config={**CONFIG, "base_seed": 2})
    a, b = read_provenance(tmp_path / "a.parquet"), read_provenance(tmp_path / "b.parquet")
    assert a["config_sha256"] != b["config_sha256"]


def test_interrupted_write_leaves_old_file_and_no_temp(tmp_path):
    target = tmp_path / "x.txt"
    target.write_text("old")

    def boom(tmp):
        tmp.write_text("half")
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        atomic_write(target, boom)
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["x.txt"]


@pytest.mark.parametrize(
    "edit,match",
    [
        (lambda d: d.drop(columns="reason"), "missing column"),
        (lambda d: d.assign(extra=1), "unexpected column"),
        (lambda d: d.assign(failed=True), "failed=True must have value NaN"),
        (lambda d: d.assign(value=np.nan), "NaN value must have failed=True"),
    ],
)
def test_contract_violations_are_rejected(edit, match):
    with pytest.raises(ValueError, match=match):
        check_frame(edit(_frame()))


def test_trial_rms_fails_a_trial_if_any_point_failed():
    err = np.array([[3.0, 4.0], [1.0, np.nan]])
    value, failed = trial_rms(err)
    assert value[0] == pytest.approx(np.sqrt(12.5), rel=1e-15)
    assert failed.tolist() == [False, True] and np.isnan(value[1])
