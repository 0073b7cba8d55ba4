"""The method ranking on small hand-made summary tables whose ranks are known."""

import numpy as np
import pandas as pd
import pytest

from eyebench.study import ranking
from eyebench.study.numbers import MAX_NUMBERS, count_numbers
from eyebench.study.ranking import Task, advice, conditions, rank_conditions, ranking_table

TASK = Task(
    "tri",
    "Triangulation",
    ("paper", "opencv", "optimal"),
    (("triangulation", ("err3d_mm",), ""),),
    names=(("optimal", "the optimal method"),),
)


def rows(spec):
    """spec: {(sweep, x): {method: (rmse, failure_rate)}} -> summary rows."""
    out = []
    for (sweep, x), methods in spec.items():
        for m, (rmse, fail) in methods.items():
            out.append(
                {
                    "study": "triangulation", "sweep": sweep, "x": x, "method": m,
                    "variant": "", "metric": "err3d_mm", "rmse": rmse, "failure_rate": fail,
                }
            )  # fmt: skip
    return pd.DataFrame(out)


# optimal best in 3 of 4 conditions, paper best in one; opencv always last (2x the best)
SPEC = {
    ("sigma_px", 0.5): {"paper": (1.05, 0.0), "opencv": (2.0, 0.0), "optimal": (1.0, 0.0)},
    ("sigma_px", 1.0): {"paper": (2.1, 0.0), "opencv": (4.0, 0.0), "optimal": (2.0, 0.0)},
    ("convergence_deg", 2.0): {"paper": (5.0, 0.0), "opencv": (12.0, 0.5), "optimal": (6.0, 0.0)},
    ("convergence_deg", 30.0): {"paper": (1.5, 0.0), "opencv": (2.0, 0.0), "optimal": (1.0, 0.0)},
}


def test_ranks_and_near_best_per_condition_are_those_of_the_hand_made_table():
    long = rank_conditions(conditions(TASK, [rows(SPEC)]))
    got = long.set_index(["condition", "method"])
    assert got.loc[("triangulation sigma_px=0.5 err3d_mm", "optimal"), "rank"] == 1
    assert got.loc[("triangulation convergence_deg=2 err3d_mm", "paper"), "rank"] == 1
    assert got.loc[("triangulation convergence_deg=2 err3d_mm", "opencv"), "rank"] == 3
    # paper within 10 % of the best at sigma 0.5 (1.05) and 1.0 (2.1), not at 30 deg (1.5)
    near = got.xs("paper", level="method")["near_best"]
    assert near.sum() == 3
    assert not got.loc[("triangulation convergence_deg=30 err3d_mm", "paper"), "near_best"]


def test_median_rank_share_and_failures_over_conditions():
    r = ranking_table([rows(SPEC)], base_seed=7, tasks=[TASK]).set_index("method")
    assert list(r.index) == ["optimal", "paper", "opencv"]  # best median rank first
    assert r.loc["optimal", "median_rank"] == 1.0  # ranks 1, 1, 2, 1
    assert r.loc["paper", "median_rank"] == 2.0  # ranks 2, 2, 1, 2
    assert r.loc["opencv", "median_rank"] == 3.0
    assert r.loc["paper", "share_near_best"] == 0.75
    assert r.loc["optimal", "share_near_best"] == 0.75  # 6 against 5 at 2 deg is 20 % off
    assert r.loc["opencv", "failure_rate"] == pytest.approx(0.125)
    assert r.loc["opencv", "worst_failure"] == 0.5
    assert "convergence angle" in r.loc["opencv", "worst_failure_at"]
    for m in r.index:  # the bootstrap interval holds the median rank
        assert r.loc[m, "rank_lo"] <= r.loc[m, "median_rank"] <= r.loc[m, "rank_hi"]
    again = ranking_table([rows(SPEC)], base_seed=7, tasks=[TASK])
    pd.testing.assert_frame_equal(again.set_index("method"), r)  # seeded: reproducible


def test_exact_results_tie_and_an_all_failed_method_ranks_last():
    spec = {
        ("sigma_px", 0.0): {"paper": (0.0, 0.0), "opencv": (np.nan, 1.0), "optimal": (1e-12, 0.0)}
    }
    long = rank_conditions(conditions(TASK, [rows(spec)])).set_index("method")
    assert long.loc["paper", "rank"] == long.loc["optimal", "rank"] == 1.5
    assert long.loc["opencv", "rank"] == 3 and not long.loc["opencv", "near_best"]


def test_a_method_that_fails_often_is_not_near_the_best():
    spec = {("s", 1.0): {"paper": (1.0, 0.2), "opencv": (1.05, 0.0), "optimal": (3.0, 0.0)}}
    long = rank_conditions(conditions(TASK, [rows(spec)])).set_index("method")
    assert long.loc["paper", "rank"] == 1  # ranked by RMSE over the trials that did not fail
    assert not long.loc["paper", "near_best"]  # but 20 % failed trials: not near the best
    assert long.loc["opencv", "near_best"]


def test_advice_names_the_best_method_and_when_not_to_use_it_in_at_most_three_numbers():
    summary = rows(SPEC)
    table = ranking_table([summary], base_seed=7, tasks=[TASK])
    long = rank_conditions(conditions(TASK, [summary]))
    f = advice(TASK, table, long)
    assert f.text.startswith("Triangulation: use the optimal method (near the best in 75 %")
    # where optimal is furthest from the best: 2 deg convergence, where paper is better
    assert "not at convergence angle of the optical axes = 2 deg" in f.text
    assert "where paper is better" in f.text
    assert "avoid opencv" in f.text  # never near the best
    assert count_numbers(f.text) <= MAX_NUMBERS
    assert f.table == "tables/ranking.csv"


def test_real_tables_are_one_more_data_set():
    task = Task(
        "tri",
        "Triangulation",
        ("paper", "optimal"),
        (("triangulation", ("err3d_mm",), ""),),
        (
            (
                "real_stereo",
                ("grid_fit",),
                "label",
                (),
                (("paper", "paper_3_2/stereo_calibrate"), ("optimal", "optimal/stereo_calibrate")),
            ),
        ),
    )
    real = pd.DataFrame(
        {"dataset": "opencv_stereo", "method": ["paper_3_2", "optimal", "optimal"],
         "variant": ["stereo_calibrate", "stereo_calibrate", "paper_dlt"], "metric": "grid_fit",
         "rmse": [0.02, 0.01, 0.5], "n": 13, "n_failed": 0}
    )  # fmt: skip
    long = conditions(task, [rows(SPEC)], {"real_stereo": real})
    assert "real_stereo opencv_stereo grid_fit" in set(long["condition"])
    real_rows = long[long["condition"].str.startswith("real")]
    assert sorted(real_rows["method"]) == ["optimal", "paper"]  # paper_dlt variant not mapped
    assert set(long.loc[long["condition"].str.startswith("real"), "where"]) == {
        "on the real data set opencv_stereo"
    }
    table = ranking_table([rows(SPEC)], {"real_stereo": real}, tasks=[task])
    assert table.set_index("method").loc["optimal", "n_conditions"] == 5


def test_every_task_lists_its_sources():
    keys = [t.key for t in ranking.TASKS]
    assert keys == ["backprojection", "calibration", "location", "triangulation", "handeye"]
    for t in ranking.TASKS:
        assert t.methods and t.sources
