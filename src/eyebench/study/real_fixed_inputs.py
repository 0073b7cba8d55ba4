"""The data set directories of the real fixed-camera studies and the files their jobs read.

The workflow calls :func:`rig_input_files` and :func:`stereo_input_files` (the
:attr:`~eyebench.study.registry.Study.inputs` of ``real_rig`` and ``real_stereo``) while
Snakemake builds its DAG. They check every data set first (:func:`eyebench.real.rig.load_rig`,
about 50 ms a rig; :func:`eyebench.real.stereo.check_stereo`, everything but the corner
detection), so that bad data stops the run, naming the file and row, before any job runs; and
a change of any file of a data set reruns its study. The modules that check are imported only
when these are called, so importing this module costs nothing.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from eyebench import real


def data_dirs(config: Mapping, kind: str) -> list[Path]:
    """The directories of ``config["real_data"][kind]`` (:func:`eyebench.real.data_dirs`:
    ``eyebench:<name>`` is the package's copy, relative paths are read from the working
    directory, the project root where Snakemake runs)."""
    return real.data_dirs(config, kind)


def input_files(config: Mapping, kind: str) -> list[str]:
    """Every file of every data set directory of ``real_data.<kind>`` (not hidden ones).

    Raises
    ------
    ValueError
        A directory is missing or has no ``dataset.yaml`` (its content is checked by the job,
        before it computes anything).
    """
    out = []
    for d in data_dirs(config, kind):
        if not (d / "dataset.yaml").is_file():
            what = "no such directory" if not d.is_dir() else "no dataset.yaml in it"
            raise ValueError(f"real_data.{kind}: {d}: {what}")
        out += sorted(str(p) for p in d.iterdir() if p.is_file() and not p.name.startswith("."))
    return out


def rig_input_files(config: Mapping) -> list[str]:
    """The files of ``real_data.rig`` (:func:`input_files`), each data set loaded and checked.

    Raises
    ------
    ValueError
        From :func:`eyebench.real.rig.load_rig`: the file and row that are wrong.
    """
    from eyebench.real.rig import load_rig

    for d in data_dirs(config, "rig"):
        load_rig(d)
    return input_files(config, "rig")


def stereo_input_files(config: Mapping) -> list[str]:
    """The files of ``real_data.stereo`` (:func:`input_files`), each data set checked by
    :func:`eyebench.real.stereo.check_stereo` (all but the corner detection).

    Raises
    ------
    ValueError
        The file and entry (or line) that are wrong.
    """
    from eyebench.real.stereo import check_stereo

    for d in data_dirs(config, "stereo"):
        check_stereo(d)
    return input_files(config, "stereo")


def uncertainty_real_input_files(config: Mapping) -> list[str]:
    """The data files the ``uncertainty_real`` job reads (every rig, stereo and eye-in-hand
    data set): the registry's ``inputs`` of that study, here so that the workflow need not
    import the uncertainty study (SciPy's statistics, about 0.5 s) while it builds its DAG."""
    from eyebench.study import real_eye_in_hand

    return (
        input_files(config, "rig")
        + input_files(config, "stereo")
        + real_eye_in_hand.input_files(config, check=False)
    )
