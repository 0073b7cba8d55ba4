"""The code version in the provenance: :mod:`eyebench._code` and its use by the study's files.

``eyebench.__version__`` changes only at a release; the provenance also records
``code_sha256``, a hash of the source a result's modules run (with every eyebench module they
import), so that results of different code are told apart. The pipeline-level tests (a stale
chunk is refused, an edited module reruns its study, a docstring edit reruns nothing) are in
``test_reliability_pipeline.py``.
"""

from pathlib import Path

import pytest

from eyebench import _code
from eyebench._workspace import copy_package
from eyebench.study import plan, tidy

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def package(tmp_path) -> Path:
    """A copy of the eyebench source to edit."""
    return copy_package(tmp_path, data=False)


def edit(path: Path, old: str, new: str) -> None:
    text = path.read_text()
    assert old in text, f"{path.name}: {old!r} not found"
    path.write_text(text.replace(old, new, 1))


def test_the_closure_of_a_study_holds_what_it_imports_and_nothing_else():
    mods = _code.module_closure("eyebench.study.triangulation")
    for needed in (
        "eyebench",
        "eyebench.study",
        "eyebench.study.triangulation",
        "eyebench.paper.fixed",  # via "from eyebench import paper" -> paper/__init__
        "eyebench.baselines.triangulation",
        "eyebench.bounds",
        "eyebench.study.tidy",
        "eyebench._code",  # tidy imports it
    ):
        assert needed in mods, needed
    for other in ("eyebench.study.figures", "eyebench.study.findings", "eyebench.bench"):
        assert other not in mods, other
    assert mods == sorted(mods)


def test_unknown_module_is_refused():
    with pytest.raises(ValueError, match="not a module of the package"):
        _code.module_closure("eyebench.study.nothing")
    with pytest.raises(ValueError, match="names"):
        _code.code_sha256([])


def test_package_modules_lists_every_source_file():
    mods = _code.package_modules()
    assert "eyebench" in mods and "eyebench.paper.fixed" in mods and "eyebench._code" in mods
    assert "eyebench.paper._small" in mods  # the compiled module, by its C source
    sources = [
        *(ROOT / "src" / "eyebench").rglob("*.py"),
        *(ROOT / "src" / "eyebench").rglob("*.c"),
    ]
    assert len(mods) == len(sources)


def test_an_edit_of_the_c_kernels_changes_the_hash_of_the_studies_that_run_them(package):
    studies = ["eyebench.study.triangulation", "eyebench.study.dlt", "eyebench.study.eye_in_hand"]
    assert "eyebench.paper._small" in _code.module_closure(studies[0], package)
    before = {s: _code.code_sha256(s, package) for s in studies}
    edit(package / "paper" / "_small.c", "#define SAFE_MAX 1e60", "#define SAFE_MAX 1e50")
    after = {s: _code.code_sha256(s, package) for s in studies}
    assert all(after[s] != before[s] for s in studies)


def test_a_code_change_changes_the_hash_of_every_study_that_runs_it(package):
    studies = ["eyebench.study.triangulation", "eyebench.study.dlt", "eyebench.study.eye_in_hand"]
    before = {s: _code.code_sha256(s, package) for s in studies}
    fixed = package / "paper" / "fixed.py"
    edit(fixed, "COPLANAR_TOL = 1e-9", "COPLANAR_TOL = 1e-8")
    after = {s: _code.code_sha256(s, package) for s in studies}
    # paper/__init__ imports fixed, so every study that imports eyebench.paper is affected
    assert all(after[s] != before[s] for s in studies)


def test_docstrings_comments_and_layout_change_no_hash(package):
    name = "eyebench.study.triangulation"
    before = _code.code_sha256(name, package)
    fixed = package / "paper" / "fixed.py"
    edit(fixed, '"""Calibrate a fixed camera', '"""Calibrate (edited) a fixed camera')
    edit(fixed, "COPLANAR_TOL = 1e-9", "COPLANAR_TOL = 1e-9  # a new comment\n\n")
    module_doc = package / "study" / "triangulation.py"
    edit(module_doc, '"""Two-camera triangulation study', '"""Edited: two-camera triangulation')
    assert _code.code_sha256(name, package) == before


def test_modules_outside_the_closure_do_not_count(package):
    name = "eyebench.study.triangulation"
    before = _code.code_sha256(name, package)
    (package / "study" / "figures.py").write_text("X = 1\n")
    assert _code.code_sha256(name, package) == before
    (package / "study" / "_common.py").write_text(
        (package / "study" / "_common.py").read_text() + "\nX = 1\n"
    )
    assert _code.code_sha256(name, package) != before


def test_a_relative_import_is_followed(package):
    (package / "study" / "extra.py").write_text("from ._common import deg\n")
    (package / "study" / "extra2.py").write_text("from . import extra\n")
    mods = _code.module_closure("eyebench.study.extra2", package)
    assert {"eyebench.study.extra", "eyebench.study._common", "eyebench.study"} <= set(mods)


def test_chunk_provenance_records_the_hash_of_the_chunk_code(tmp_path):
    import pandas as pd

    from eyebench.study.runner import run_job_to_file

    cfg = {
        "base_seed": 1,
        "triangulation": {
            "trials": 2,
            "chunks": 1,
            "n_points": 3,
            "extent_mm": 100.0,
            "nominal": {"sigma_px": 0.5, "convergence_deg": 30.0, "distance_mm": 1000.0},
            "sweeps": {"sigma_px": [0.5]},
        },
    }
    out = tmp_path / "chunk0.parquet"
    run_job_to_file("triangulation", "sigma_px", 0.5, 0, 2, 7, cfg["triangulation"], cfg, str(out))
    prov = tidy.read_provenance(out)
    assert prov["code_sha256"] == plan.chunk_code_sha256("triangulation")
    assert prov["code_modules"] == sorted(plan.chunk_code_modules("triangulation"))
    assert len(pd.read_parquet(out)) > 0


def test_the_workflow_parameter_is_the_code_hash():
    assert plan.code_version("eyebench.study.figures") == _code.code_sha256(
        "eyebench.study.figures"
    )
    assert plan.chunk_code_sha256("dlt") == _code.code_sha256(
        ["eyebench.study.dlt", "eyebench.study.runner"]
    )
    with pytest.raises(ValueError, match="study"):
        plan.chunk_code_modules("psi_map")
