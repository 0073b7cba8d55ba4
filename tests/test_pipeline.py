"""End to end: the smoke config through Snakemake, checked against committed numbers.

The smoke run (configs/smoke.yaml: every study, sweep and rule of the default DAG, 2 points per
sweep, 20 trials) runs in a temporary copy of the workflow. Its headline numbers are compared
with ``tests/expected/smoke_headline.json``, produced by this module's ``__main__`` from a smoke
run (``python tests/test_pipeline.py <results dir>``). Seeds are fixed, so the numbers are
deterministic on one platform; the tolerance rtol = 1e-6 only absorbs cross-platform floating
point (BLAS, libm) in the iterative calibrations and the IK, which is far below the Monte-Carlo
error the bootstrap intervals describe (several per cent with 20 trials). Noise-free rows of
the exact methods must be exact to 1e-9 (mm, or px for reprojection).
"""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from eyebench.study import plan, registry

ROOT = Path(__file__).resolve().parents[1]
EXPECTED = ROOT / "tests" / "expected" / "smoke_headline.json"
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
SNAKEFMT = str(Path(sys.executable).with_name("snakefmt"))
RTOL = 1e-6
EXACT_TOL = 1e-9
HEADLINE_STATS = [
    "rmse",
    "rmse_lo",
    "rmse_hi",
    "median",
    "p95",
    "max",
    "failure_rate",
    "efficiency",
]
KEY = ["study", "sweep", "x", "method", "variant", "metric"]
# biased by construction even without noise: the printed line through the base origin, psi = 0
NOT_EXACT = {("paper", "printed"), ("paper", "corrected_psi0")}
# the studies with the generic sweep figures: every metric at every sweep point
GENERIC = [s.name for s in registry.monte_carlo_studies() if s.figures == registry.SWEEP_FIGURES]

pytestmark = [pytest.mark.pipeline, pytest.mark.xdist_group("pipeline")]


def _copy_workflow(dst: Path) -> None:
    for name in ("Snakefile", "workflow", "configs", "report"):
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, dst / name)
        else:
            shutil.copy2(src, dst / name)


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    work = tmp_path_factory.mktemp("smoke")
    _copy_workflow(work)
    cmd = [
        SNAKEMAKE,
        "--configfile",
        "configs/smoke.yaml",
        "--cores",
        "2",
        "--scheduler",
        "greedy",
        "-q",
    ]
    run = subprocess.run(cmd, cwd=work, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    return work


def headline_records(results: Path) -> list[dict]:
    """The headline rows as JSON-ready records (key columns + statistics)."""
    h = pd.read_csv(results / "tables" / "headline.csv", keep_default_na=False, na_values=[""])
    h["variant"] = h["variant"].astype("string").fillna("").astype(str)
    out = []
    for _, r in h.iterrows():
        rec = {k: (float(r[k]) if k == "x" else str(r[k])) for k in KEY}
        rec.update({s: (None if pd.isna(r[s]) else float(r[s])) for s in HEADLINE_STATS})
        out.append(rec)
    return out


def test_headline_matches_expected(smoke):
    got = {tuple(r[k] for k in KEY): r for r in headline_records(smoke / "results")}
    want = {tuple(r[k] for k in KEY): r for r in json.loads(EXPECTED.read_text())["headline"]}
    assert got.keys() == want.keys()
    for key, w in want.items():
        for s in HEADLINE_STATS:
            if w[s] is None:
                assert got[key][s] is None, (key, s)
            else:
                assert got[key][s] == pytest.approx(w[s], rel=RTOL, abs=1e-12), (key, s)


def test_noise_free_rows_are_exact(smoke):
    checked = 0
    for study in GENERIC:
        s = pd.read_csv(
            smoke / "results" / "tables" / f"{study}.csv", keep_default_na=False, na_values=[""]
        )
        s["variant"] = s["variant"].astype("string").fillna("").astype(str)
        zero = s[(s["sweep"] == "sigma_px") & (s["x"] == 0.0)]
        for _, r in zero.iterrows():
            if (r["method"], r["variant"]) in NOT_EXACT:
                assert r["rmse"] > 1e-3, r.to_dict()  # the biased variants really are biased
                continue
            assert r["failure_rate"] == 0.0, r.to_dict()
            assert r["max"] <= EXACT_TOL, r.to_dict()
            checked += 1
    assert checked >= 15


def test_tidy_tables_keep_the_contract(smoke):
    from eyebench.study.tidy import read_provenance, read_tidy

    for study in GENERIC:
        path = smoke / "results" / "tidy" / f"{study}.parquet"
        df = read_tidy(path)
        section = __import__("yaml").safe_load((smoke / "configs" / "smoke.yaml").read_text())[
            study
        ]
        n_sweep_points = sum(len(v) for v in section["sweeps"].values())
        per_method_metric = df.groupby(["method", "variant", "metric"]).size()
        assert (per_method_metric == n_sweep_points * section["trials"]).all()
        assert read_provenance(path)["config_sha256"]


def test_every_table_carries_a_provenance_record(smoke):
    """Parquet tables in their metadata, CSV-only tables in a ``.provenance.json`` sidecar."""
    from eyebench.study.tidy import read_provenance, sidecar_path

    tables = sorted((smoke / "results" / "tables").glob("*.csv"))
    tables += sorted((smoke / "results" / "tidy").glob("*.csv"))
    assert len(tables) >= 14
    for csv in tables:
        parquet = csv.with_suffix(".parquet")
        if parquet.exists():
            prov = read_provenance(parquet)
        else:
            prov = json.loads(sidecar_path(csv).read_text())
        assert prov is not None, csv.name
        assert len(prov["code_sha256"]) == 64 and prov["eyebench_version"], csv.name
        assert prov["dependencies"]["opencv-python-headless"], csv.name
    headline = json.loads((smoke / "results" / "tables" / "headline.provenance.json").read_text())
    assert headline["config_keys"] == ["base_seed", "bootstrap", *sorted(plan.MC_STUDIES)]


def test_figures_and_report_inputs_exist(smoke):
    res = smoke / "results"
    pngs = sorted(p.name for p in (res / "figures").rglob("*.png"))
    assert {"psi_map.png", "printed_vs_corrected.png", "scene3d.png", "sigma_px.png"} <= set(pngs)
    text = (res / "findings.rst").read_text()
    assert "Findings" in text and "mm" in text


def test_report_builds(smoke):
    cmd = [SNAKEMAKE, "--configfile", "configs/smoke.yaml", "--report", "results/report.html", "-q"]
    run = subprocess.run(cmd, cwd=smoke, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-3000:]
    assert (smoke / "results" / "report.html").stat().st_size > 100_000


def test_a_config_listing_only_the_headline_sweeps_runs_only_those(smoke, tmp_path):
    """A config file's sweeps are the sweeps that run (not merged with the default's).

    Every study keeps only its headline sweep, so the lens-distance figure and the hand-eye
    budget are not built; the headline table is the smoke run's, number for number (each job's
    seed is a hash of its identity).
    """
    import yaml

    work = tmp_path / "narrow"
    work.mkdir()
    _copy_workflow(work)
    smoke_cfg = yaml.safe_load((ROOT / "configs" / "smoke.yaml").read_text())
    default = yaml.safe_load((ROOT / "configs" / "default.yaml").read_text())
    narrow = {}
    for study in plan.MC_STUDIES:
        sweep = default[study]["headline"]["sweep"]
        narrow[study] = {"sweeps": {sweep: smoke_cfg[study]["sweeps"][sweep]}}
    (work / "configs" / "narrow.yaml").write_text(yaml.safe_dump(narrow))
    cmd = [SNAKEMAKE, "--configfile", "configs/smoke.yaml", "configs/narrow.yaml"]
    run = subprocess.run(
        [*cmd, "--cores", "2", "-q"], cwd=work, capture_output=True, text=True, timeout=600
    )
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    assert "eye_in_hand: the config file lists sweeps ['sigma_px']; not running" in run.stderr
    for study, section in narrow.items():
        ran = {p.name for p in (work / "results" / "raw" / study).iterdir()}
        assert ran == set(section["sweeps"]), study
    assert not (work / "results" / "figures" / "printed_vs_corrected.png").exists()
    assert not (work / "results" / "tables" / "handeye_budget.csv").exists()
    assert "Triangulation, nominal" in (work / "results" / "findings.rst").read_text()
    got = pd.read_csv(work / "results" / "tables" / "headline.csv")
    want = pd.read_csv(smoke / "results" / "tables" / "headline.csv")
    pd.testing.assert_frame_equal(got, want, check_exact=True)


def test_lint_is_clean_but_for_the_conda_notice(tmp_path):
    _copy_workflow(tmp_path)  # never in the user's tree: the Snakefile sees its results/
    run = subprocess.run(
        [SNAKEMAKE, "--lint", "--configfile", "configs/smoke.yaml"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    items = [
        ln.strip() for ln in (run.stdout + run.stderr).splitlines() if ln.strip().startswith("* ")
    ]
    assert items, "expected at least the conda/container notice"
    assert all(i.startswith("* Specify a conda environment or container") for i in items), items


def test_snakefmt_check_passes():
    run = subprocess.run(
        [SNAKEFMT, "--check", "Snakefile", "workflow/rules"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert run.returncode == 0, run.stdout + run.stderr


def _write_expected(results: Path) -> None:
    EXPECTED.parent.mkdir(parents=True, exist_ok=True)
    payload = {
        "source": "headline table of a smoke run (snakemake --configfile configs/smoke.yaml)",
        "rtol": RTOL,
        "headline": headline_records(results),
    }
    EXPECTED.write_text(json.dumps(payload, indent=1, sort_keys=True) + "\n")


if __name__ == "__main__":
    _write_expected(Path(sys.argv[1]))
    print(f"wrote {EXPECTED}")
