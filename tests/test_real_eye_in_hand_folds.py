"""The real eye-in-hand study's fold file, which the uncertainty_real job reads.

:func:`eyebench.study.real_eye_in_hand.write_folds` stores what each leave-one-view-out fold
calibrated (intrinsics, board poses, the REPROJ(PARK) refinement and its covariance);
:func:`~eyebench.study.real_eye_in_hand.read_folds` gives it back bit for bit, or refuses a
damaged or mismatched file naming it; :func:`eyebench.study.uncertainty.heldout_eye_in_hand`
given those folds computes the same table as when it calibrates them itself, without
calibrating. Data: the noise-free synthetic set of tests/test_real_eye_in_hand.py (8 views).
"""

from __future__ import annotations

import dataclasses
import json
import zipfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from test_real_eye_in_hand import _synthetic_set

from eyebench.real.eye_in_hand import leave_one_view_out_with_folds
from eyebench.real.eye_in_hand_data import load_eye_in_hand
from eyebench.study import real_eye_in_hand as R
from eyebench.study import registry
from eyebench.study import uncertainty as S
from eyebench.study.tidy import write_checksum

#: The ``folds`` setting and its held-out views (R.select_folds(8, 3)).
FOLDS, VIEWS = 3, [0, 4, 7]
ARRAYS = ("K", "dist", "board2cam", "cam2flange", "board2base", "cov")


@pytest.fixture(scope="module")
def folds(tmp_path_factory):
    """The synthetic set, its folds computed in process, and their fold file."""
    d = tmp_path_factory.mktemp("folds")
    data = load_eye_in_hand(_synthetic_set(d / "set", 15, True))
    assert R.select_folds(data.n_views, FOLDS) == VIEWS
    _, computed = leave_one_view_out_with_folds(data, views=VIEWS)
    path = d / "folds.npz"
    R.write_folds({data.name: computed}, path, R.fold_scope([data], FOLDS))
    return data, computed, path


def test_every_fold_reads_back_bit_for_bit(folds):
    data, computed, path = folds
    got = R.read_folds(path, [data], FOLDS)[data.name]
    assert sorted(got) == VIEWS
    for f in computed:
        assert f.ok, f.reason
        g = got[f.view]
        assert g.ok and g.rms == f.rms
        for name in ARRAYS:
            # the file stores the float64 arrays themselves: the same bits, not close ones
            np.testing.assert_array_equal(getattr(g, name), getattr(f, name), strict=True)


def test_the_same_folds_give_the_same_bytes(folds, tmp_path):
    data, computed, path = folds
    again = tmp_path / "again.npz"
    R.write_folds({data.name: computed}, again, R.fold_scope([data], FOLDS))
    assert again.read_bytes() == path.read_bytes()
    with np.load(path) as z:  # a plain .npz: numpy reads it
        assert z["0_K"].shape == (3, 3)


def test_uncertainty_reads_the_folds_instead_of_calibrating(folds, monkeypatch):
    data, _, path = folds
    own = S.heldout_eye_in_hand(data, np.random.default_rng(3), 50, VIEWS)
    read = R.read_folds(path, [data], FOLDS)[data.name]

    def calibrate(*args, **kwargs):
        raise AssertionError("heldout_eye_in_hand calibrated although it was given the folds")

    monkeypatch.setattr(S, "_eih_calibration", calibrate)
    shared = S.heldout_eye_in_hand(data, np.random.default_rng(3), 50, VIEWS, read)
    # the same arithmetic on the same bits in one process: equal, not merely close
    pd.testing.assert_frame_equal(shared, own, check_exact=True)
    with pytest.raises(ValueError, match=r"no calibration of view\(s\) \[1\]"):
        S.heldout_eye_in_hand(data, np.random.default_rng(3), 0, [0, 1], read)


def _copy(path: Path, tmp_path: Path) -> Path:
    out = tmp_path / path.name
    out.write_bytes(path.read_bytes())
    write_checksum(out)
    return out


def test_a_damaged_file_is_refused_naming_it(folds, tmp_path):
    data, _, path = folds
    bad = _copy(path, tmp_path)
    raw = bytearray(bad.read_bytes())
    raw[len(raw) // 2] ^= 0xFF
    bad.write_bytes(bytes(raw))
    with pytest.raises(ValueError, match=rf"{bad}: checksum mismatch"):
        R.read_folds(bad, [data], FOLDS)
    bad.with_name(bad.name + ".sha256").unlink()
    with pytest.raises(ValueError, match=rf"{bad}: no checksum file"):
        R.read_folds(bad, [data], FOLDS)
    bad.write_bytes(b"not a zip")
    write_checksum(bad)
    with pytest.raises(ValueError, match=rf"{bad}: not a fold file"):
        R.read_folds(bad, [data], FOLDS)


def _rewrite_index(path: Path, tmp_path: Path, edit) -> Path:
    """A copy of the fold file whose index.json ``edit`` changed (with a valid checksum)."""
    out = tmp_path / f"edited_{path.name}"
    with zipfile.ZipFile(path) as src, zipfile.ZipFile(out, "w") as dst:
        for info in src.infolist():
            data = src.read(info)
            if info.filename == "index.json":
                index = json.loads(data)
                edit(index)
                data = json.dumps(index).encode()
            dst.writestr(info, data)
    write_checksum(out)
    return out


def test_a_file_of_other_data_folds_or_code_is_refused(folds, tmp_path):
    data, _, path = folds
    with pytest.raises(ValueError, match=rf"{path}: computed from other data or folds.*folds"):
        R.read_folds(path, [data], 4)  # the views of another setting
    other = load_eye_in_hand(_synthetic_set(tmp_path / "other", 16, True))
    with pytest.raises(ValueError, match="computed from other data or folds"):
        R.read_folds(path, [other], FOLDS)

    def old_code(index):
        index["provenance"]["code_sha256"] = "0" * 64

    with pytest.raises(ValueError, match="computed by other code"):
        R.read_folds(_rewrite_index(path, tmp_path, old_code), [data], FOLDS)

    def drop_fold(index):
        index["folds"] = index["folds"][:2]

    with pytest.raises(ValueError, match=r"no fold of synthetic_15 for held-out view\(s\) \[7\]"):
        R.read_folds(_rewrite_index(path, tmp_path, drop_fold), [data], FOLDS)


def test_the_uncertainty_rule_reads_the_fold_file_with_its_checksum():
    """Snakemake orders the two jobs by the file, and a repaired file reruns the reader."""
    source = registry.study("real_eye_in_hand")
    reader = registry.study("uncertainty_real")
    assert reader.read_files() == {
        "folds": source.outputs["folds"],
        "folds_sha256": source.outputs["folds_sha256"],
    }
    assert source.outputs["folds_sha256"] == source.outputs["folds"] + ".sha256"


def test_a_study_may_read_only_a_checksummed_output_of_another():
    base = registry.study("uncertainty_real")
    odd = dataclasses.replace(base, name="odd", reads={"folds": "results/tidy/nowhere.npz"})
    with pytest.raises(RuntimeError, match="odd reads results/tidy/nowhere.npz, which no table"):
        registry._check_reads((*registry.STUDIES, odd))
    registry._check_reads(registry.STUDIES)
