"""Labels of the report's figures: study, swept parameter (with unit), metric."""

import numpy as np
import pandas as pd

from eyebench.study.report_labels import FIXED, KEYS, labels, sweep_figure_labels, swept


def test_sweep_figure_labels_read_the_study_metrics_from_the_table(tmp_path):
    rows = [
        {"study": "dlt", "sweep": "origin_depth_mm", "x": 0.0, "method": m, "metric": k,
         "failure_rate": f, "efficiency": e}
        for m, f, e in [("paper", 0.2, 1.5), ("crlb", 0.0, np.nan)]
        for k in ("reproj_px", "err3d_mm")
    ]  # fmt: skip
    rows.append({**rows[0], "sweep": "n_points", "failure_rate": 0.0, "efficiency": np.nan})
    path = tmp_path / "dlt.csv"
    pd.DataFrame(rows).to_csv(path, index=False)
    got = sweep_figure_labels("dlt", "origin_depth_mm", path)
    assert tuple(got) == KEYS
    assert got["study"] == "Fixed camera: calibration"
    assert got["swept parameter"] == "signed depth of the world origin (mm)"
    assert got["metric"] == "RMS reprojection error, held-out (px), RMS 3D error (mm)"
    # the same metric label on every sweep figure of the study (see the function's docstring)
    assert sweep_figure_labels("dlt", "n_points", path)["metric"] == got["metric"]


def test_hand_eye_and_fixed_labels_have_the_same_keys():
    assert swept("handeye", "rot_spread_deg") == "rotation spread of the calibration poses (deg)"
    assert swept("handeye", "n_poses") == "number of calibration poses"
    assert tuple(labels("handeye", "x", "y")) == KEYS
    for name, lab in FIXED.items():
        assert tuple(lab) == KEYS, name
