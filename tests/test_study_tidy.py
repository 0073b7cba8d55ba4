"""Tidy tables: contract, atomic writes, provenance, failures kept as rows."""

import io
import json

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from eyebench.study import tidy
from eyebench.study._common import Rows, trial_rms
from eyebench.study.tidy import (
    COLUMNS,
    atomic_write,
    check_frame,
    checksum_path,
    checksum_problem,
    config_hash,
    config_scope,
    read_provenance,
    read_tidy,
    sidecar_path,
    verify_checksum,
    write_checksum,
    write_parquet,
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


# ---- checksums and provenance on read ----------------------------------------------------------


def test_checksum_file_is_sha256sum_format(tmp_path):
    import hashlib

    path = tmp_path / "t.parquet"
    write_tidy(_frame(), path, sidecar=False)
    digest, name = checksum_path(path).read_text().split()
    assert name == "t.parquet" and digest == hashlib.sha256(path.read_bytes()).hexdigest()
    assert checksum_problem(path) is None


def _damage(path, how):
    data = bytearray(path.read_bytes())
    if how == "truncated":
        path.write_bytes(bytes(data[: len(data) // 2]))
    elif how == "flipped":
        data[len(data) // 2] ^= 0x01
        path.write_bytes(bytes(data))
    elif how == "no-checksum":
        checksum_path(path).unlink()
    else:
        checksum_path(path).write_text("garbage\n")


@pytest.mark.parametrize(
    ("how", "match"),
    [
        ("truncated", "checksum mismatch"),
        ("flipped", "checksum mismatch"),
        ("no-checksum", "no checksum file"),
        ("bad-checksum-file", "unreadable checksum file"),
    ],
)
def test_read_tidy_refuses_a_damaged_file_naming_it(tmp_path, how, match):
    good, bad = tmp_path / "good.parquet", tmp_path / "bad.parquet"
    for path in (good, bad):
        write_tidy(_frame(), path, config=CONFIG, sidecar=False)
    _damage(bad, how)
    with pytest.raises(ValueError, match=match) as err:
        read_tidy([good, bad])
    assert "bad.parquet" in str(err.value)
    with pytest.raises(ValueError, match=match):
        verify_checksum(bad)


@pytest.mark.parametrize(
    ("edit", "field"),
    [
        (lambda p: p.update(config_sha256="0" * 64), "config_sha256"),
        (lambda p: p.update(eyebench_version="9.9.9"), "eyebench_version"),
        (lambda p: p.update(python="2.7.18"), "python"),
        (lambda p: p["dependencies"].update(scipy="0.1"), "dependencies.scipy"),
        (lambda p: p["dependencies"].pop("pyarrow"), "dependencies.pyarrow"),
    ],
)
def test_read_tidy_refuses_mixed_provenance_naming_the_file_and_field(tmp_path, edit, field):
    paths = [tmp_path / f"c{i}.parquet" for i in range(3)]
    for path in paths:
        write_tidy(_frame(), path, config=CONFIG, sidecar=False)
    prov = read_provenance(paths[2])
    edit(prov)
    write_parquet(read_tidy(paths[2]), paths[2], prov)
    write_checksum(paths[2])
    assert len(read_tidy(paths[:2])) == 2 * len(_frame())
    with pytest.raises(ValueError, match="provenance differs") as err:
        read_tidy(paths)
    assert "c2.parquet" in str(err.value) and field in str(err.value)


def test_read_tidy_refuses_a_file_without_provenance(tmp_path):
    path = tmp_path / "bare.parquet"
    write_parquet(_frame(), path, None)
    write_checksum(path)
    with pytest.raises(ValueError, match="bare.parquet: no provenance record"):
        read_tidy(path)


def test_read_tidy_checks_the_expected_config_hash(tmp_path):
    path = tmp_path / "t.parquet"
    write_tidy(_frame(), path, config=CONFIG, sidecar=False)
    assert len(read_tidy(path, expect_config_sha256=config_hash(CONFIG))) == len(_frame())
    with pytest.raises(ValueError, match="t.parquet: provenance field config_sha256"):
        read_tidy(path, expect_config_sha256=config_hash({**CONFIG, "base_seed": 2}))


def test_config_scope_ignores_the_other_studies():
    cfg = {"base_seed": 1, "bootstrap": {"level": 0.95}, "dlt": {"trials": 3}, "locate": {"a": 1}}
    scope = config_scope(cfg, "dlt")
    assert scope == {"base_seed": 1, "dlt": {"trials": 3}}
    other = {**cfg, "locate": {"a": 2}, "bootstrap": {"level": 0.9}}
    assert config_hash(config_scope(other, "dlt")) == config_hash(scope)
    assert config_hash(config_scope({**cfg, "base_seed": 2}, "dlt")) != config_hash(scope)
    assert config_hash(config_scope(other, "dlt", bootstrap=True)) != config_hash(
        config_scope(cfg, "dlt", bootstrap=True)
    )
    with pytest.raises(ValueError, match="study"):
        config_scope(cfg, "triangulation")


@pytest.mark.parametrize("n", [0, 1, 7, 8, 9, 1000])
def test_arrow_columns_from_buffers_equal_pyarrows_own(n):
    """``tidy.arrow_column`` builds the arrays ``pa.array`` would (it avoids pa.array's pandas
    import): same type, values, NaN and no nulls, so the chunk files keep their bytes."""
    rng = np.random.default_rng(n)
    words = np.array(["", "paper", "ψ = 0", "a longer reason: ray parallel"], dtype=object)
    columns = {
        "str": words[rng.integers(0, len(words), n)],
        "float64": np.where(rng.random(n) < 0.2, np.nan, rng.normal(size=n)),
        "int64": rng.integers(-(2**40), 2**40, n),
        "bool": rng.random(n) < 0.5,
    }
    for kind, values in columns.items():
        ours = tidy.arrow_column(values, kind)
        theirs = pa.array(values, type=tidy._ARROW_TYPES[kind])
        assert ours.type == theirs.type and ours.null_count == 0, kind
        got, want = (a.to_numpy(zero_copy_only=False) for a in (ours, theirs))
        np.testing.assert_array_equal(got, want, err_msg=kind)  # NaN equal to NaN
    table = lambda make: pa.Table.from_arrays(  # noqa: E731
        [make(v, k) for k, v in columns.items()], names=list(columns)
    )
    a, b = io.BytesIO(), io.BytesIO()
    pq.write_table(table(tidy.arrow_column), a)
    pq.write_table(table(lambda v, k: pa.array(v, type=tidy._ARROW_TYPES[k])), b)
    assert a.getvalue() == b.getvalue()


def test_a_chunk_job_writes_its_file_without_importing_pandas(tmp_path):
    """Start-up: the chunk writer (pyarrow only) imports no pandas, whose import costs a job
    about as much as numpy's and OpenCV's together."""
    import subprocess
    import sys

    code = f"""
import sys
import numpy as np
from eyebench.study.tidy import write_rows
cols = {{"study": np.array(["dlt"] * 3, object), "sweep": np.array(["n_points"] * 3, object),
        "x": np.full(3, 8.0), "method": np.array(["paper"] * 3, object),
        "variant": np.array([""] * 3, object), "chunk": np.zeros(3, np.int64),
        "trial": np.arange(3), "metric": np.array(["err3d_mm"] * 3, object),
        "value": np.array([0.1, np.nan, 0.3]), "failed": np.array([False, True, False]),
        "reason": np.array(["", "degenerate", ""], object)}}
write_rows(cols, {str(tmp_path / "c.parquet")!r}, {{"code_sha256": "x"}})
raise SystemExit("pandas" in sys.modules)
"""
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stdout + res.stderr
    back = pq.read_table(tmp_path / "c.parquet").to_pandas()
    assert back["failed"].tolist() == [False, True, False] and np.isnan(back["value"][1])


# ---- CSV: the bytes of pandas' to_csv, written faster ---------------------------------------

_floats = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 5e-324, 1e-300, 0.1, 1.0, 1e17, np.nan]),
)
_texts = st.one_of(
    st.text(max_size=8),
    st.sampled_from(["", "a,b", 'say "x"', "two\nlines", "cr\rhere", " pad ", "ü", "nan"]),
)


@st.composite
def _frames(draw):
    n = draw(st.integers(0, 12))
    return pd.DataFrame(
        {
            "f": draw(st.lists(_floats, min_size=n, max_size=n)),
            # few distinct values: the path that formats each distinct float once
            "x": draw(st.lists(st.sampled_from([0.0, -0.0, 2.5, np.nan]), min_size=n, max_size=n)),
            "i": np.asarray(
                draw(st.lists(st.integers(-(2**63), 2**63 - 1), min_size=n, max_size=n)), np.int64
            ),
            "b": np.asarray(draw(st.lists(st.booleans(), min_size=n, max_size=n)), bool),
            "s": pd.array(draw(st.lists(_texts, min_size=n, max_size=n)), dtype="str"),
            "o": pd.Series(draw(st.lists(_texts, min_size=n, max_size=n)), dtype=object),
        }
    )


@given(_frames())
@settings(deadline=None)
@example(pd.DataFrame({"f": [-0.0, 0.0, -0.0], "s": pd.array(["a", "b,c", ""], dtype="str")}))
@example(
    pd.DataFrame(
        {"f": [np.nan, np.inf, -np.inf, 1e308], "s": pd.array(["", "", "", ""], dtype="str")}
    )
)
@example(pd.DataFrame({"f": np.zeros(0), "s": pd.array([], dtype="str")}))  # header only
def test_write_csv_writes_the_bytes_of_pandas_to_csv(tmp_path_factory, df):
    # The study's tables must not change by a bit: the same text for every value, quoting and
    # line end as pandas' df.to_csv(index=False, float_format="%.17g").
    d = tmp_path_factory.mktemp("csv")
    tidy.write_csv(df, d / "fast.csv")
    df.to_csv(d / "pandas.csv", index=False, float_format="%.17g")
    assert (d / "fast.csv").read_bytes() == (d / "pandas.csv").read_bytes()


@pytest.mark.parametrize(
    "column",
    [
        pd.array([1, None, 3], dtype="Int64"),  # a nullable integer column
        pd.Series([1.5, "a", None], dtype=object),  # mixed objects
        pd.array(["a", None, "c"], dtype="str"),  # a missing string
        np.array([1.5, 2.5, 3.5], dtype=np.float32),
    ],
)
def test_write_csv_hands_other_columns_to_pandas(tmp_path, column):
    df = pd.DataFrame({"c": column, "v": [0.1, 0.2, 0.3]})
    assert tidy._csv_fields(df) is None
    tidy.write_csv(df, tmp_path / "fast.csv")
    df.to_csv(tmp_path / "pandas.csv", index=False, float_format="%.17g")
    assert (tmp_path / "fast.csv").read_bytes() == (tmp_path / "pandas.csv").read_bytes()


def test_check_frame_keeps_string_columns_read_from_parquet(tmp_path):
    # strings already of the contract's dtype are kept, the others cast: equal frames either way
    df = _frame()
    as_objects = df.astype({c: object for c, t in COLUMNS.items() if t == "str"})
    pd.testing.assert_frame_equal(check_frame(df), check_frame(as_objects), check_exact=True)
    assert all(check_frame(df)[c].dtype == df[c].dtype for c in COLUMNS)
