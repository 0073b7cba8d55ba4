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
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from conftest import SMOKE_GROUP

from eyebench._workspace import copy_workflow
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
# biased by construction even without noise: the printed line through the base origin, psi = 0,
# and, through the eye-in-hand camera's real lens (kuka_hand), the corrected formula, which has no
# lens model (the OpenCV route undistorts and stays exact)
NOT_EXACT = {("paper", "printed"), ("paper", "corrected_psi0")}
NOT_EXACT_WITH_LENS = {"eye_in_hand": {("paper", "corrected")}}
# rows that describe the scene (how far the points reach in the image), not an error
SCENE = "scene"
# the studies with the generic sweep figures: every metric at every sweep point
GENERIC = [s.name for s in registry.monte_carlo_studies() if s.figures == registry.SWEEP_FIGURES]

pytestmark = [pytest.mark.pipeline, pytest.mark.xdist_group(SMOKE_GROUP)]


@pytest.fixture(scope="module")
def smoke(smoke_run):
    """The session's smoke run (tests/conftest.py)."""
    return smoke_run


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


def assert_headline_is_the_expected(results: Path) -> None:
    """The headline table of a run equals tests/expected/smoke_headline.json (rtol RTOL)."""
    got = {tuple(r[k] for k in KEY): r for r in headline_records(results)}
    want = {tuple(r[k] for k in KEY): r for r in json.loads(EXPECTED.read_text())["headline"]}
    assert got.keys() == want.keys()
    for key, w in want.items():
        for s in HEADLINE_STATS:
            if w[s] is None:
                assert got[key][s] is None, (key, s)
            else:
                assert got[key][s] == pytest.approx(w[s], rel=RTOL, abs=1e-12), (key, s)


def test_headline_matches_expected(smoke):
    assert_headline_is_the_expected(smoke / "results")


def test_noise_free_rows_are_exact(smoke):
    checked = 0
    for study in GENERIC:
        s = pd.read_csv(
            smoke / "results" / "tables" / f"{study}.csv", keep_default_na=False, na_values=[""]
        )
        s["variant"] = s["variant"].astype("string").fillna("").astype(str)
        zero = s[(s["sweep"] == "sigma_px") & (s["x"] == 0.0)]
        for _, r in zero.iterrows():
            if r["method"] == SCENE:
                assert 0.0 < r["max"] <= 1.0, r.to_dict()
                continue
            if (r["method"], r["variant"]) in NOT_EXACT | NOT_EXACT_WITH_LENS.get(study, set()):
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
    # the studies of the headline (the uncertainty study has no headline row)
    heads = sorted(st.name for st in registry.monte_carlo_studies() if st.in_headline)
    assert headline["config_keys"] == ["base_seed", "bootstrap", *heads]


def test_figures_and_report_inputs_exist(smoke):
    res = smoke / "results"
    pngs = sorted(p.name for p in (res / "figures").rglob("*.png"))
    assert {"psi_map.png", "printed_vs_corrected.png", "scene3d.png", "sigma_px.png"} <= set(pngs)


NUM = r"[-−]?\d+(?:\.\d+)?(?: × 10[⁻⁰¹²³⁴⁵⁶⁷⁸⁹]+)?"
STATS = ["rmse", "rmse_lo", "rmse_hi", "mean", "median", "p95", "max"]
# findings section title -> the study whose summary table its numbers come from
MC_SECTIONS = {
    "Eye-in-hand (section 2)": "eye_in_hand",
    "Fixed camera: calibration (section 3.1)": "dlt",
    "Fixed camera: one image, one known coordinate (section 3.2)": "locate",
    "Fixed cameras: two-image triangulation (section 3.2, eq. 3-2)": "triangulation",
}
HANDEYE_SECTION = "Eye-in-hand end to end (hand-eye calibration)"
ZHANG_SECTION = "Real data: Zhang (1998)"
# the metric and unit of each study's nominal sentence
HEADLINE_METRIC = {"eye_in_hand": "err3d_mm", "dlt": "reproj_px", "locate": "err3d_mm"}
HEADLINE_METRIC["triangulation"] = "err3d_mm"
UNIT = {study: "px" if m.endswith("_px") else "mm" for study, m in HEADLINE_METRIC.items()}


def _findings_sections(results: Path) -> dict[str, str]:
    parts = re.split(r"\n([^\n]+)\n-{3,}\n", (results / "findings.rst").read_text())
    return dict(zip(parts[1::2], parts[2::2], strict=True))


def _cells(df: pd.DataFrame, columns) -> np.ndarray:
    v = df[list(columns)].to_numpy(float).ravel()
    return v[np.isfinite(v)]


def _numbers_with_units(text: str) -> list[tuple[str, str]]:
    return re.findall(rf"(?<![\w.])({NUM}) (mm|px|deg|%)", text)


def test_the_findings_numbers_are_the_tables_numbers(smoke):
    """Every number of the findings is a number of the summary tables, as formatted there.

    Per Monte-Carlo study: every RMSE with its interval, ``a [lo, hi] mm``, is one row's
    (rmse, rmse_lo, rmse_hi) to the three significant digits printed; every other length,
    pixel or angle is a statistic of a row or a swept value (the psi-map sentence: a statistic
    of the psi map, and its seam plane at 450 mm along the axis, a constant of the map); every
    percentage a row's failure rate or the relative difference of two RMSEs of one sweep (and
    any number may be a named threshold of :mod:`eyebench.study.findings`); every ratio ("r
    times") the ratio of two RMSEs of one sweep; the first sentence states the paper method's
    RMSE and interval of the headline table and its ratio to the bound (every other method's
    is in the tables: at most three numbers a finding). Hand-eye: every length, angle and
    percentage is a cell of the hand-eye summary or budget table (medians to two digits), of
    the medians of the method named before it where one is. Zhang: every decimal and
    percentage is a cell of zhang.csv. (Membership, not position: a number swapped for another
    of the same table is not caught, except in the nominal sentences.)
    """
    from eyebench.study import findings
    from eyebench.study.aggregate import fmt

    # the findings' named thresholds (module constants), which sentences may state
    limits = [
        v
        for k, v in vars(findings).items()
        if k.isupper() and isinstance(v, int | float) and not isinstance(v, bool)
    ]
    named = {f"{v:g}" for v in limits} | {fmt(v) for v in limits}
    named_rates = {f"{100.0 * v:g}" for v in limits}
    res = smoke / "results"
    sections = _findings_sections(res)
    assert set(MC_SECTIONS) | {HANDEYE_SECTION, ZHANG_SECTION} <= set(sections), list(sections)
    psi = pd.read_parquet(res / "tidy" / "psi_map.parquet").groupby("psi_deg")["err_mm"]
    psi_numbers = {fmt(v) for v in [*psi.max(), *psi.median(), *psi.min()]}
    psi_numbers |= {f"{a:.6g}" for a in psi.max().index} | {"450"}
    checked = 0
    for title, study in MC_SECTIONS.items():
        body, t = sections[title], pd.read_csv(res / "tables" / f"{study}.csv")
        rows = {(fmt(r.rmse), fmt(r.rmse_lo), fmt(r.rmse_hi)) for r in t.itertuples()}
        triples = re.findall(rf"({NUM}) \[({NUM}), ({NUM})\] (?:mm|px)", body)
        assert triples, title
        assert not [x for x in triples if x not in rows], f"{title}: intervals not in {study}.csv"
        allowed = {fmt(v) for v in _cells(t, STATS)} | {f"{x:.6g}" for x in t["x"]} | named
        if study == "eye_in_hand":
            allowed |= psi_numbers
        rates = {fmt(100.0 * v) for v in t["failure_rate"]} | named_rates
        singles = _numbers_with_units(re.sub(rf"{NUM} \[{NUM}, {NUM}\]", "", body))
        ratios = re.findall(rf"({NUM}) times", body)
        listed = re.search(r"RMSE / bound: (.*?) \(", body)
        ratios += re.findall(NUM, listed.group(1)) if listed else []
        pairs = set(named)  # two rows of one condition, or a row's values at two sweep points
        # dropna=False: the empty variant reads back as NaN, which groupby would drop
        by_row = t.groupby(["sweep", "method", "variant"], dropna=False)
        for _, g in [*t.groupby(["sweep", "x"]), *by_row]:
            v = g["rmse"].dropna().to_numpy()
            pairs |= {fmt(a / b) for a in v for b in v if b}
            # "differ from it by at most p %": the relative difference of two RMSEs
            rates |= {fmt(100.0 * abs(a / b - 1.0)) for a in v for b in v if b}
        assert not [r for r in ratios if r not in pairs], f"{title}: ratios of no two RMSEs"
        stray = [(n, u) for n, u in singles if n not in (rates if u == "%" else allowed)]
        assert not stray, f"{title}: numbers that are in no row of {study}.csv: {stray}"
        checked += len(triples) + len(singles) + len(ratios)

    # the nominal sentence (a study's first) states the headline table's row of the paper's
    # method (the corrected ray for eye-in-hand) with its interval, and its ratio to the bound
    # (at most three numbers a finding: the other methods are in the tables)
    head = pd.read_csv(res / "tables" / "headline.csv")
    head["variant"] = head["variant"].fillna("")
    for title, study in MC_SECTIONS.items():
        first = next(b for b in re.split(r"^- ", sections[title], flags=re.M) if b.strip())
        rows = head[(head["study"] == study) & (head["metric"] == HEADLINE_METRIC[study])]
        assert len(rows) >= 4, study
        paper = rows[(rows["method"] == "paper") & (rows["variant"].isin(["", "corrected"]))]
        r = paper.iloc[0]
        triple = f"{fmt(r.rmse)} [{fmt(r.rmse_lo)}, {fmt(r.rmse_hi)}] {UNIT[study]}"
        assert triple in first, (study, triple)
        bound = rows[rows["method"] == "crlb"]
        assert f"{fmt(r.rmse / bound['rmse'].iloc[0])} times" in first, (study, "efficiency")

    body = sections[HANDEYE_SECTION]
    summary = pd.read_csv(res / "tables" / "handeye.csv")
    budget = pd.read_csv(res / "tables" / "handeye_budget.csv")

    def handeye_numbers(method: str | None, stats=STATS) -> dict[str, set]:
        """Allowed numbers by unit: any row's (method None), or the median of that method's
        rows of a metric in that unit, and its budget rows."""
        s = summary if method is None else summary[summary["method"] == method]
        b = budget if method is None else budget[budget["method"] == method]
        out = {}
        for unit in ("mm", "deg", "px"):
            cells = _cells(s[s["metric"].str.endswith("_" + unit)], stats)
            out[unit] = {f"{v:.2g}" for v in cells} | {fmt(v) for v in cells} | named
            out[unit] |= {f"{x:.6g}" for x in summary["x"]}
        out["mm"] |= {fmt(v) for v in _cells(b, ["rmse_mm", "total_rmse_mm", "rss_mm"])}
        shares = [*s["failure_rate"], *b["share"].dropna()]
        out["%"] = {f"{100.0 * v:.0f}" for v in shares} | {f"{100.0 * v:.2f}" for v in shares}
        out["%"] |= {fmt(100.0 * v) for v in shares}
        out["%"] |= named_rates
        return out

    def stray(numbers, allowed):
        return [(n, u) for n, u in numbers if n not in allowed[u]]

    # the numbers right after a method's name (up to the next , ; : or parenthesis) are
    # medians of that method's rows in that unit (or its budget's); the others any row's
    # escaped: labels such as REPROJ(PARK) hold regular-expression characters
    methods = "|".join(re.escape(m) for m in sorted(set(summary["method"]), key=len, reverse=True))
    for method, chunk in re.findall(rf"\b({methods}) ([^,;:()]*)", body):
        wrong = stray(_numbers_with_units(chunk), handeye_numbers(method, ["median"]))
        assert not wrong, f"hand-eye findings: {method} {chunk!r}: not {method}'s: {wrong}"
    singles = _numbers_with_units(body)
    wrong = stray(singles, handeye_numbers(None))
    assert not wrong, f"hand-eye findings: numbers in neither hand-eye table: {wrong}"
    checked += len(singles)
    # Zhang: every decimal and percentage is a cell of zhang.csv (or the share of a difference
    # its skew effect explains), as formatted there
    z = pd.read_csv(res / "tables" / "zhang.csv").set_index("parameter")
    cells = _cells(z, ["published", "opencv", "diff", "rel_diff", "skew_effect"])
    allowed = {f"{v:{f}}" for v in cells for f in (".2f", ".3f", "+.3f", ".4g")} | named
    allowed |= {fmt(abs(v)) for v in cells}  # the one number format (sign written apart)
    allowed.add(fmt(float(np.hypot(z.loc["u0", "diff"], z.loc["v0", "diff"]))))  # pp offset
    rates = {f"{100.0 * v:+.3f}" for v in cells} | named_rates
    rates |= {fmt(abs(100.0 * v)) for v in cells}
    shares = (z["skew_effect"] / z["diff"]).dropna()
    rates |= {f"{100.0 * v:.0f}" for v in shares} | {fmt(100.0 * v) for v in shares}
    body = sections[ZHANG_SECTION]
    decimals = re.findall(r"(?<![\w.])([-+]?\d+\.\d+)(?![\d.]| %)", body)
    percents = re.findall(r"(?<![\w.])([-+]?\d+(?:\.\d+)?) %", body)
    assert decimals and percents
    assert not [n for n in decimals if n not in allowed], "Zhang: numbers not in zhang.csv"
    assert not [n for n in percents if n not in rates], "Zhang: percentages not from zhang.csv"
    checked += len(decimals) + len(percents)
    # the findings really are numbers: 109 in the smoke run (at most three a finding, issue 15;
    # the rest is in the tables), so a floor of 90 catches findings that lost their numbers
    assert checked >= 90, checked


def test_every_finding_carries_at_most_three_numbers(smoke):
    """Issue 15, strict for every section of the smoke run's findings (the Monte-Carlo, the
    real-data and the uncertainty studies', and the glance lists): each bullet is one claim
    with at most :data:`eyebench.study.numbers.MAX_NUMBERS` numbers (a normal run only warns)."""
    from eyebench.study.numbers import MAX_NUMBERS, count_numbers

    text = (smoke / "results" / "findings.rst").read_text()
    bullets = [ln[2:] for ln in text.splitlines() if ln.startswith("- ")]
    sections = _findings_sections(smoke / "results")
    assert len(bullets) >= 30 and len(sections) >= 8, list(sections)
    long = [(count_numbers(b), b) for b in bullets if count_numbers(b) > MAX_NUMBERS]
    assert not long, long
    assert not re.search(r"\d[eE][+-]\d", text), "a number not in numbers.py's format"


def test_report_builds(smoke, source_snapshot):
    cmd = [SNAKEMAKE, "--configfile", "configs/smoke.yaml", "--report", "results/report.html", "-q"]
    run = subprocess.run(
        cmd, cwd=smoke, env=source_snapshot, capture_output=True, text=True, timeout=300
    )
    assert run.returncode == 0, run.stderr[-3000:]
    assert (smoke / "results" / "report.html").stat().st_size > 100_000


@pytest.mark.xdist_group("narrow")  # not the smoke run's: it runs beside it
def test_a_config_listing_only_the_headline_sweeps_runs_only_those(source_snapshot, tmp_path):
    """A config file's sweeps are the sweeps that run (not merged with the default's).

    Every study keeps only its headline sweep, so the lens-distance figure and the hand-eye
    budget are not built; the headline table is the smoke run's (each job's seed is a hash of
    its identity): the committed one, as :func:`test_headline_matches_expected` checks the
    smoke run's. (It does not wait for the session's smoke run, so that the two run at once.)
    """
    import yaml

    work = copy_workflow(tmp_path / "narrow")
    smoke_cfg = yaml.safe_load((ROOT / "configs" / "smoke.yaml").read_text())
    default = yaml.safe_load((ROOT / "configs" / "default.yaml").read_text())
    narrow = {}
    for study in plan.MC_STUDIES:
        sweep = default[study]["headline"]["sweep"]
        narrow[study] = {"sweeps": {sweep: smoke_cfg[study]["sweeps"][sweep]}}
    (work / "configs" / "narrow.yaml").write_text(yaml.safe_dump(narrow))
    cmd = [SNAKEMAKE, "--configfile", "configs/smoke.yaml", "configs/narrow.yaml"]
    run = subprocess.run(
        [*cmd, "--cores", "2", "-q"],
        cwd=work,
        env=source_snapshot,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    assert "eye_in_hand: the config file lists sweeps ['sigma_px']; not running" in run.stderr
    for study, section in narrow.items():
        ran = {p.name for p in (work / "results" / "raw" / study).iterdir()}
        assert ran == set(section["sweeps"]), study
    assert not (work / "results" / "figures" / "printed_vs_corrected.png").exists()
    assert not (work / "results" / "tables" / "handeye_budget.csv").exists()
    text = (work / "results" / "findings.rst").read_text()
    assert "the paper's least squares (3-2) has an RMS 3D error" in text
    assert_headline_is_the_expected(work / "results")


def test_lint_is_clean(tmp_path):
    """``--lint`` finds nothing (run blocks need no conda environment: they only start jobs)."""
    copy_workflow(tmp_path)  # never in the user's tree: the Snakefile sees its results/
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
    assert run.returncode == 0 and not items, items
    assert "your workflow is in a good condition" in run.stdout + run.stderr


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
