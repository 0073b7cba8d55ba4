"""The paper's zero cases (known coordinate = 0, after eqs. 2-4, 2-6, 2-8): a deterministic map.

For a known coordinate equal to 0 the paper does not cut its line: it returns the image point
``p0`` with that coordinate set to 0 (``x = x0, y = y0`` for ``z = 0``). This module measures
that on the table plane ``z = 0`` through the base origin: the free camera of the eye-in-hand
lens-distance scene (:func:`eyebench.study.eye_in_hand.free_camera`, lens
:data:`LENS_DISTANCE` mm from the base origin, roll 0) images a ``grid_u`` x ``grid_v`` grid of
pixels over its whole image; the truth is the corrected ray's cut of ``z = 0``, the estimate
``paper.backproject(..., "z", 0.0, "printed")`` (the zero case). No noise: the table holds the
formula's own error, mm, per pixel.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd

from eyebench import paper, scenes
from eyebench.study.eye_in_hand import free_camera
from eyebench.study.tidy import provenance, sidecar_path, write_csv, write_json, write_text

#: Lens distance from the base origin (mm), as in the psi map.
LENS_DISTANCE = 800.0
#: Pixel grid (columns, rows) over the whole image.
GRID = (16, 12)


def zero_case_map(grid_u: int = GRID[0], grid_v: int = GRID[1]) -> pd.DataFrame:
    """The zero case's 3D error over a pixel grid on the plane ``z = 0``.

    Parameters
    ----------
    grid_u, grid_v : int
        Grid size over the image (columns, rows), >= 2 each.

    Returns
    -------
    pandas.DataFrame
        Columns ``u``, ``v`` (px), ``err_mm`` (3D distance between the zero-case result and the
        ray's cut of ``z = 0``), ``ok`` (False where the ray misses the plane in front of the
        lens; ``err_mm`` is NaN there).
    """
    if int(grid_u) < 2 or int(grid_v) < 2:
        raise ValueError(f"grid: expected at least 2 x 2 pixels, got {grid_u} x {grid_v}")
    intr = scenes.HAND_INTRINSICS
    cam = free_camera(LENS_DISTANCE, 0.0, intr)
    u = np.linspace(0.0, intr.width - 1.0, int(grid_u))
    v = np.linspace(0.0, intr.height - 1.0, int(grid_v))
    uu, vv = np.meshgrid(u, v)
    uv = np.column_stack([uu.ravel(), vv.ravel()])
    truth, ok1 = paper.backproject(cam, uv, "z", 0.0, "corrected", errors="mask")
    est, ok2 = paper.backproject(cam, uv, "z", 0.0, "printed", errors="mask")
    ok = ok1 & ok2
    err = np.linalg.norm(est - truth, axis=1)
    err[~ok] = np.nan
    return pd.DataFrame({"u": uv[:, 0], "v": uv[:, 1], "err_mm": err, "ok": ok})


def zero_case_summary(m: pd.DataFrame) -> pd.DataFrame:
    """One row: RMS, median, 5th and 95th percentile and max of the map's error, mm."""
    e = m.loc[m["ok"], "err_mm"].to_numpy(dtype=float)
    if e.size == 0:
        raise ValueError("zero_case_summary: no grid pixel's ray meets the plane z = 0")
    return pd.DataFrame(
        [
            {
                "plane": "z = 0",
                "n": int(e.size),
                "rmse": float(np.sqrt(np.mean(e**2))),
                "median": float(np.median(e)),
                "p5": float(np.percentile(e, 5)),
                "p95": float(np.percentile(e, 95)),
                "max": float(e.max()),
            }
        ]
    )


def write_zero_cases(
    csv: str, config: Mapping | None = None, html_path: str | None = None
) -> pd.DataFrame:
    """Compute the map, write its one-row summary ``csv`` (+ provenance sidecar, and an HTML
    page if ``html_path``); returns it."""
    table = zero_case_summary(zero_case_map())
    write_csv(table, csv)
    write_json(provenance(config, code=__name__), sidecar_path(csv))
    if html_path is not None:
        from eyebench.study.aggregate import fmt, to_html

        shown = table.copy()
        for c in ("rmse", "median", "p5", "p95", "max"):
            shown[c] = shown[c].map(fmt)
        note = "3D error (mm) of the zero case over a pixel grid of the whole image, no noise."
        write_text(to_html(shown, "The paper's zero cases (known z = 0)", note), html_path)
    return table


def run_table(section: Mapping, outputs: Mapping[str, str], config: Mapping) -> None:
    """The zero_cases table study's job (:mod:`eyebench.study.registry`): its three files."""
    write_zero_cases(outputs["csv"], config=None, html_path=outputs["html"])
