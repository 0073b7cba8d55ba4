"""The error of the psi = 0 simplification (eq. 2-1) over the image: a deterministic map.

For each roll ``psi`` of ``psi_deg``, the free camera of the eye-in-hand lens-distance scene
(:func:`eyebench.scenes.setups.free_camera`, lens 800 mm from the base origin, looking down
20 degrees off vertical at a table 450 mm away; intrinsics of the preset ``camera``,
:mod:`eyebench.scenes.presets`) images the plane ``z = h`` of the point on its optical axis.
For a ``grid_u`` x ``grid_v`` grid of pixels over the whole image, the true point
is the corrected back-projection with the true camera and the estimate the same with eq. (2-1)
(``psi_zero=True``); the table holds the 3D distance between them, mm. No noise: the map shows
the bias of the simplification alone (the map is of undistorted pixels: distortion moves
where a point images, not the psi = 0 error at a pixel).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd

from eyebench import paper, scenes
from eyebench.scenes.presets import camera_preset
from eyebench.scenes.setups import FREE_DISTANCE, free_camera
from eyebench.study.tidy import (
    provenance,
    write_checksum,
    write_csv,
    write_json,
    write_parquet,
)

LENS_DISTANCE = 800.0


def error_map(section: Mapping) -> pd.DataFrame:
    """The psi = 0 error over a pixel grid for every psi of the section.

    Parameters
    ----------
    section : mapping
        ``grid_u``, ``grid_v`` (grid size), ``psi_deg`` (list of rolls, degrees), ``camera``
        (a preset name, default ``kuka_hand``).

    Returns
    -------
    pandas.DataFrame
        Columns ``psi_deg``, ``u`` (px), ``v`` (px), ``err_mm``, ``camera`` (the preset's
        name); one row per grid pixel and psi.
    """
    name = str(section.get("camera", "kuka_hand"))
    intr = camera_preset(name).intrinsics
    u = np.linspace(0.0, intr.width - 1.0, int(section["grid_u"]))
    v = np.linspace(0.0, intr.height - 1.0, int(section["grid_v"]))
    uu, vv = np.meshgrid(u, v)
    uv = np.column_stack([uu.ravel(), vv.ravel()])
    frames = []
    for psi_deg in section["psi_deg"]:
        cam = free_camera(LENS_DISTANCE, float(np.deg2rad(psi_deg)), intr)
        h = float((cam.lens_array + FREE_DISTANCE * scenes.optical_axis(cam))[2])
        truth, ok1 = paper.backproject(cam, uv, "z", h, "corrected", errors="mask")
        est, ok2 = paper.backproject(cam, uv, "z", h, "corrected", psi_zero=True, errors="mask")
        err = np.linalg.norm(est - truth, axis=1)
        err[~(ok1 & ok2)] = np.nan
        frames.append(
            pd.DataFrame(
                {
                    "psi_deg": float(psi_deg),
                    "u": uv[:, 0],
                    "v": uv[:, 1],
                    "err_mm": err,
                    "camera": name,
                }
            )
        )
    return pd.concat(frames, ignore_index=True)


def run_table(section: Mapping, outputs: Mapping[str, str], config: Mapping | None = None) -> None:
    """Compute :func:`error_map` and write it (the table-study contract of the registry).

    Parameters
    ----------
    section : mapping
        Config ``psi_map``.
    outputs : mapping
        ``parquet`` (with its checksum file ``sha256``), ``csv`` and ``provenance`` paths.
    config : mapping or None
        The experiment config, hashed into the provenance.
    """
    df = error_map(section)
    prov = provenance(config, code=__name__)
    write_parquet(df, outputs["parquet"], prov)
    write_checksum(outputs["parquet"])
    write_csv(df, outputs["csv"])
    write_json(prov, outputs["provenance"])
