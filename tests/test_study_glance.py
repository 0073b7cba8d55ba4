"""The verdict and ranking pages and their findings sentences."""

import pandas as pd
from test_study_ranking import SPEC, rows
from test_study_verdicts import HEAD, eye_in_hand

from eyebench.study import glance
from eyebench.study.numbers import MAX_NUMBERS, count_numbers
from eyebench.study.tidy import write_checksum, write_csv


def test_errata_table_has_every_erratum():
    e = glance.read_errata("docs/paper-errata.md")
    assert list(e["id"]) == [f"E{i}" for i in range(1, 9)]
    assert glance.read_errata(None).empty


def test_pages_are_written_with_links_and_sentences_have_at_most_three_numbers(tmp_path):
    eih, tri = tmp_path / "eye_in_hand.csv", tmp_path / "triangulation.csv"
    write_csv(eye_in_hand(lambda psi: 1.0 + psi), eih)
    t = rows(SPEC)
    for col in ("rmse_lo", "rmse_hi"):
        t[col] = t["rmse"]
    t["n"], t["n_failed"], t["top_reason"] = 100, 0, ""
    write_csv(t, tri)
    for p in (eih, tri):
        write_checksum(p)
    out = tmp_path / "v.csv"
    hrefs = {"figures/eye_in_hand/psi_deg.png": "../abc123/psi_deg.png"}
    v = glance.write_verdicts(
        [eih, tri], HEAD, out, tmp_path / "v.html", errata="docs/paper-errata.md", hrefs=hrefs
    )
    page = (tmp_path / "v.html").read_text()
    assert "href='../abc123/psi_deg.png'" in page  # the report's address where given
    assert "href='../figures/printed_vs_corrected.png'" in page  # else relative to tables/
    assert "<tr id='E8'>" in page and "href='#E8'" in page  # verdicts link to the errata
    assert pd.read_csv(out)["claim"].tolist() == v["claim"].tolist()
    for f in glance.verdict_findings(v):
        assert count_numbers(f.text) <= MAX_NUMBERS
    r = glance.write_ranking([eih, tri], tmp_path / "r.csv", tmp_path / "r.html", base_seed=1)
    page = (tmp_path / "r.html").read_text()
    assert "Two-image triangulation (eq. 3-2): use the optimal method" in page
    sentences = glance.advice_findings(r, [eye_in_hand(lambda psi: 1.0 + psi), rows(SPEC)])
    assert [s.text.split(":")[0] for s in sentences] == [
        "Back-projection with one known coordinate (section 2)",
        "Two-image triangulation (eq. 3-2)",
    ]


def test_a_summary_of_another_shape_is_skipped(tmp_path):
    """The uncertainty study's table has no metric/rmse columns: the pages leave it out."""
    other = tmp_path / "uncertainty.csv"
    write_csv(pd.DataFrame({"study": ["uncertainty"], "quantity": ["q"], "ratio": [1.0]}), other)
    write_checksum(other)
    tri = tmp_path / "triangulation.csv"
    t = rows(SPEC)
    t["rmse_lo"], t["rmse_hi"], t["n"], t["n_failed"], t["top_reason"] = (
        t["rmse"],
        t["rmse"],
        9,
        0,
        "",
    )
    write_csv(t, tri)
    write_checksum(tri)
    assert len(glance.read_summaries([other, tri])) == 1
    r = glance.write_ranking([other, tri], tmp_path / "r.csv", tmp_path / "r.html")
    assert set(r["task"]) == {"triangulation"}


def test_a_condition_naming_many_sweep_points_keeps_the_sentence_within_the_budget():
    """The default study's DLT verdict holds except at seven origin depths: the sentence names
    the ratio and points to the verdict table's list, which it keeps whole."""
    depths = ", ".join(f"{d} mm" for d in (-100, -10, -1, 0, 1, 10, 100))
    row = {
        "title": "The DLT with a34 = 1, eq. (3-1)",
        "where": "at signed depth of the world origin = 1 mm",
        "verdict": "holds with a condition",
        "number": "held-out reprojection RMSE, paper's DLT / normalised DLT",
        "synthetic": "20200 [922, 35700] times",
        "condition": f"except at origin depth = {depths}",
    }
    short = {**row, "condition": "only at origin depth = 1000 mm"}
    table = pd.DataFrame([row, short])
    long_f, short_f = glance.verdict_findings(table)
    assert count_numbers(long_f.text) <= MAX_NUMBERS
    assert glance.PART_OF_THE_SWEEP in long_f.text and "20200 [922, 35700]" in long_f.text
    assert short_f.text.endswith("it holds only at origin depth = 1000 mm.")
    assert table.loc[0, "condition"].endswith("100 mm")  # the table keeps the list
