"""Tests of the handeye study's report products: method summary, findings, budget, figures.

They read the study's summary table (the bootstrap summary of every study) and its budget
table, as the workflow does.
"""

from __future__ import annotations

import re
from pathlib import Path

import matplotlib
import matplotlib.image
import matplotlib.transforms
import numpy as np
import pandas as pd
import pytest

from eyebench.handeye import METHODS, budget_table
from eyebench.study import handeye as he_study
from eyebench.study.aggregate import summarize_tidy
from eyebench.study.budget import budget_tables
from eyebench.study.figures import handeye_figures, style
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
    assert set(s["method"]) == {*METHODS, *he_study.REFINED}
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


@pytest.fixture
def saved_figures(monkeypatch) -> dict:
    """The matplotlib figures saved during a test and their dpi, by the name of the file they
    end up in (an atomic write saves to ``.<name>.<random>.tmp`` first). The figures are closed
    after saving but keep their artists."""
    from matplotlib.figure import Figure

    saved = {}
    real = Figure.savefig

    def savefig(self, fname, *args, **kwargs):
        name = Path(fname).name
        final = re.fullmatch(r"\.(.+)\.[^.]+\.tmp", name)
        dpi = kwargs.get("dpi") or matplotlib.rcParams["savefig.dpi"]
        saved[final.group(1) if final else name] = (self, self.dpi if dpi == "figure" else dpi)
        return real(self, fname, *args, **kwargs)

    monkeypatch.setattr(Figure, "savefig", savefig)
    return saved


def assert_readable_png(png: Path, saved, min_fraction: float = 0.0, min_pixels: int = 0):
    """The PNG has the figure's size at the saved dpi, and every axes' plotted area (inside its
    spines) has non-white pixels: at least ``min_pixels`` of them and the fraction
    ``min_fraction`` of the area. Returns the figure."""
    fig, dpi = saved
    img = matplotlib.image.imread(png)
    w, h = fig.get_size_inches() * dpi
    assert img.shape[:2] == (round(h), round(w)), (img.shape, w, h)
    assert min(img.shape[:2]) >= 400, "too small to read"
    scale = dpi / fig.dpi
    for ax in fig.axes:
        box = ax.get_window_extent().transformed(  # pixels of the PNG, origin bottom left
            matplotlib.transforms.Affine2D().scale(scale)
        )
        inset = 4  # pixels: leaves out the spines and the ticks
        area = img[
            round(h - box.y1) + inset : round(h - box.y0) - inset,
            round(box.x0) + inset : round(box.x1) - inset,
            :3,
        ]
        ink = np.any(area < 0.9, axis=-1)  # not white (nor a light grid or band)
        assert ink.sum() >= min_pixels and ink.mean() >= min_fraction, (
            f"{png.name}: axes {ax.get_title()!r} {ax.get_ylabel()!r} is blank "
            f"({ink.sum()} pixels, {ink.mean():.4f} of the area)"
        )
    return fig


def test_report_files(tidy, summary, tmp_path, saved_figures):
    path = tmp_path / "handeye.parquet"
    write_tidy(tidy, path, sidecar=False)
    table = budget_tables(path, tmp_path / "b.csv", tmp_path / "b.html", tmp_path / "b.png")
    assert set(table["budget"]) == {"paper", "noise", "psi0"}
    back = pd.read_csv(tmp_path / "b.csv")
    assert len(back) == len(table)
    html = (tmp_path / "b.html").read_text()
    assert "<table" in html and html.count("<tr") == len(table) + 1  # a header and every row

    # the budget figure: one panel per budget, a bar per method whose segments are the table's
    # shares (in %), the total RMS seam error written beside each bar, labelled axes
    fig = assert_readable_png(tmp_path / "b.png", saved_figures["b.png"], min_fraction=0.3)
    assert len(fig.axes) == 3
    for ax in fig.axes:
        budget = next(b for b in table["budget"].unique() if ax.get_title().startswith(b))
        sub = table[table["budget"] == budget]
        methods = list(dict.fromkeys(sub["method"]))
        assert [t.get_text() for t in ax.get_yticklabels()] == methods
        assert "%" in ax.get_xlabel() and "share" in ax.get_xlabel()
        widths = {}
        for bar in ax.patches:
            i = round(bar.get_y() + bar.get_height() / 2)
            widths.setdefault(methods[i], []).append(bar.get_width())
        for method in methods:
            shares = sub[sub["method"] == method]["share"].fillna(0.0).to_numpy()
            np.testing.assert_allclose(sorted(widths[method]), sorted(100.0 * shares), atol=1e-9)
        totals = sub.groupby("method", sort=False)["total_rmse_mm"].first()
        assert [t.get_text() for t in ax.texts] == [f"{totals[m]:.3g} mm" for m in methods]
        assert ax.get_legend() is not None and ax.get_legend().get_texts()

    # the method figures: per sweep, each method's median hand-eye errors (the summary's
    # medians) and failure rate, labelled axes
    csv = tmp_path / "handeye.csv"
    write_csv(summary, csv)
    write_checksum(csv)
    handeye_figures(csv, list(SECTION["sweeps"]), tmp_path / "figs")
    assert sorted(p.name for p in (tmp_path / "figs").iterdir()) == [
        "jitter_mm.png",
        "n_poses.png",
        "rot_spread_deg.png",
    ]
    labels = {f"{style(m, '')['label']}": m for m in [*METHODS, *he_study.REFINED, "oracle"]}
    for file in sorted((tmp_path / "figs").iterdir()):
        # lines and markers; a sweep of one point draws one marker per method, and where all
        # methods agree (e.g. no failure) the markers overlap: one marker is ~80 pixels
        fig = assert_readable_png(file, saved_figures[file.name], min_pixels=40)
        rot, trans, seam, failed = fig.axes
        assert "deg" in rot.get_ylabel() and "mm" in trans.get_ylabel()
        assert "mm" in seam.get_ylabel() and "%" in failed.get_ylabel()
        assert failed.get_xlabel()
        d = summary[(summary["sweep"] == file.stem) & (summary["metric"] == "he_rot_deg")]
        for line in rot.get_lines():
            want = d[d["method"] == labels[line.get_label()]].sort_values("x")
            np.testing.assert_allclose(line.get_xdata(), want["x"])
            np.testing.assert_allclose(line.get_ydata(), want["median"], rtol=1e-12)  # NaN: gap
        for line in failed.get_lines():
            want = d[d["method"] == labels[line.get_label()]].sort_values("x")
            np.testing.assert_allclose(line.get_ydata(), 100.0 * want["failure_rate"], rtol=1e-12)
        assert {labels[ln.get_label()] for ln in failed.get_lines()} >= set(METHODS)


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
