"""Benchmarks of the batched kernels and of the whole study: ``python -m eyebench.bench``.

Kernels. Each kernel of eyebench is timed against a peer computing the same thing, in the same
process, on the same data (realistic scenes of :mod:`eyebench.scenes`, exact pixels), for work
sizes from 10 to 10^6 points (a robot measures one seam of 20 to 100 points per image):

- ``triangulate``: :func:`eyebench.paper.triangulate` against ``cv2.triangulatePoints`` (plus the
  division by the homogeneous coordinate), one stereo rig, N points;
- ``backproject``: :func:`eyebench.paper.backproject` (``variant="corrected"``) against the
  OpenCV route, ``cv2.undistortPoints`` with zero distortion followed by the ray-plane cut, N
  pixels;
- ``dlt_calibrate``: :func:`eyebench.paper.dlt_calibrate` on a batch of trials of
  :data:`DLT_POINTS` points each (one trial of all the points below :data:`DLT_POINTS` points),
  one call, against a Python loop over the trials that builds each trial's system of eq. (3-1)
  and calls ``np.linalg.lstsq``; ``n`` counts trials, ``points`` the points processed.
- ``lindstrom``: Lindstrom's niter2 correction
  (:func:`eyebench.baselines.lindstrom_niter2`) then ``cv2.triangulatePoints``, against
  ``cv2.correctMatches`` (Hartley-Sturm) then ``cv2.triangulatePoints``: the same F, the same
  rig, pixels with 0.5 px noise (:func:`lindstrom_kernel`).

Every timing is the median of ``repeats`` runs after one warm-up run; eyebench and its peer are
run alternately, so that a load change on a shared machine hits both. A run of a call that takes
less than :data:`MIN_RUN_S` repeats it until the run lasts that long (the same count for both
sides) and reports the time per call. ``ratio`` is ``eyebench_s / peer_s`` (below 1: eyebench is
faster); ``max_abs_diff`` is the largest absolute difference between the two outputs (mm for
points, the entries of P for the DLT).

Study. :func:`time_study` runs ``snakemake --configfile <config>`` cold (a fresh copy of the
workflow in a temporary directory, no ``--config`` overrides, so the user's ``results/`` is never
touched) once per core count, and once more on 2 cores without the job server, and records the
wall and CPU time and the speed-up over one core.

See ``docs/performance.md`` for the method and the numbers.
"""

from __future__ import annotations

import argparse
import functools
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import pandas as pd

from eyebench import baselines, paper, scenes
from eyebench._checks import (
    check_axis,
)
from eyebench._workspace import copy_workflow, snakemake_executable

#: Points per trial of the batched DLT benchmark.
DLT_POINTS = 100
#: Work sizes (points) of the kernel benchmark.
SIZES = (10, 30, 100, 300, 1_000, 10_000, 100_000, 1_000_000)
#: Columns of ``kernels.csv``.
KERNEL_COLUMNS = [
    "kernel", "n", "points", "eyebench_s", "peer", "peer_s", "ratio", "max_abs_diff"
]  # fmt: skip
#: Shortest timed run (s): calls faster than this are repeated within a run.
MIN_RUN_S = 2e-3
#: Timed runs of a fast pair are added beyond ``repeats`` until they take about this long (s),
#: up to :data:`MAX_REPEATS`: on a shared machine the median of a few 2 ms runs still scatters.
SMALL_TOTAL_S = 0.3
MAX_REPEATS = 51
#: Columns of ``study.csv``.
STUDY_COLUMNS = ["config", "cores", "job_server", "seconds", "cpu_s", "speedup", "jobs"]
#: The speed targets of issue 6 at 10^6 points: ``(kernel, largest allowed ratio)``.
TARGETS = {"triangulate": 0.5, "backproject": 1.0, "dlt_calibrate": 0.2}
#: The target of issue 12 at every size: no kernel slower than its peer.
EVERY_SIZE_TARGET = 1.0
#: Issue 13: Lindstrom's closed form is to be no slower than OpenCV's polynomial correction at
#: the largest n. Issue 12's every-size target covers the paper's kernels only: below about 30
#: points numpy's per-call overhead (some 50 us for niter2) exceeds cv2.correctMatches' time.
TARGETS["lindstrom"] = 1.0
EVERY_SIZE_KERNELS = ("triangulate", "backproject", "dlt_calibrate")


# --------------------------------------------------------------------------------------------
# Scenes and peers
# --------------------------------------------------------------------------------------------


def stereo_scene(n: int, rng: np.random.Generator) -> dict:
    """A converging stereo rig of the fixed camera and ``n`` points in a 200 mm cube.

    Returns a dict with ``P1``, ``P2`` (3, 4), ``uv1``, ``uv2`` (n, 2) exact pixels and the
    true ``points`` (n, 3), mm.
    """
    cam1, cam2 = scenes.stereo_rig(300.0, None, 1000.0, scenes.FIXED_INTRINSICS)
    points = rng.uniform(-100.0, 100.0, size=(n, 3))
    return {
        "P1": paper.projection_matrix(cam1),
        "P2": paper.projection_matrix(cam2),
        "uv1": scenes.true_pixels(cam1, points),
        "uv2": scenes.true_pixels(cam2, points),
        "points": points,
    }


def plane_scene(n: int, rng: np.random.Generator) -> dict:
    """A fixed camera 1000 mm from the base origin and ``n`` points on the plane z = 0.

    Returns a dict with ``cam``, its OpenCV ``K`` and ``cam2base_cv``, ``uv`` (n, 2) exact pixels
    and the true ``points`` (n, 3), mm.
    """
    cam = scenes.fixed_camera((0.0, -800.0, 600.0), (0.0, 0.0, 0.0), scenes.FIXED_INTRINSICS)
    points = np.column_stack([rng.uniform(-200.0, 200.0, size=(n, 2)), np.zeros(n)])
    K, cam2base_cv = paper.opencv_from_paper(cam)
    return {
        "cam": cam,
        "K": K,
        "cam2base_cv": cam2base_cv,
        "uv": scenes.true_pixels(cam, points),
        "points": points,
    }


def dlt_scene(n_trials: int, rng: np.random.Generator, n_points: int = DLT_POINTS) -> dict:
    """``n_trials`` calibration trials of ``n_points`` points in a 300 mm cube, exact pixels.

    Returns a dict with ``points`` (n_trials, n_points, 3), mm, and ``uv`` (n_trials, n_points, 2).
    """
    cam = scenes.fixed_camera((0.0, -800.0, 600.0), (0.0, 0.0, 0.0), scenes.FIXED_INTRINSICS)
    points = rng.uniform(-150.0, 150.0, size=(n_trials, n_points, 3))
    uv = scenes.true_pixels(cam, points.reshape(-1, 3)).reshape(n_trials, n_points, 2)
    return {"points": points, "uv": uv, "P": paper.projection_matrix(cam)}


def triangulate_cv(P1, P2, uv1, uv2) -> np.ndarray:
    """``cv2.triangulatePoints`` and the division by w: (N, 2) pixels -> (N, 3) mm."""
    Xh = cv2.triangulatePoints(P1, P2, np.ascontiguousarray(uv1.T), np.ascontiguousarray(uv2.T))
    return (Xh[:3] / Xh[3]).T


def backproject_cv(K, cam2base_cv, uv, axis: str, value: float) -> np.ndarray:
    """The OpenCV route: ``cv2.undistortPoints`` (zero distortion), then the ray-plane cut.

    Written as a user of OpenCV would write it: normalised coordinates, rays rotated to base,
    ``X = c + t d`` with ``t`` from the known coordinate; (N, 2) pixels -> (N, 3) mm.
    """
    k = check_axis(axis)
    xy = cv2.undistortPoints(uv.reshape(-1, 1, 2), K, None)[:, 0, :]
    R, c = cam2base_cv[:3, :3], cam2base_cv[:3, 3]
    d = xy @ R[:, :2].T + R[:, 2]
    t = (value - c[k]) / d[:, k]
    return c + t[:, None] * d


def dlt_loop(points: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """The unbatched DLT: per trial, eq. (3-1)'s system and ``np.linalg.lstsq``; (T, 3, 4)."""
    out = np.empty((points.shape[0], 3, 4))
    for t in range(points.shape[0]):
        X, x = points[t], uv[t]
        n = X.shape[0]
        A = np.zeros((2 * n, 11))
        A[0::2, 0:3], A[0::2, 3] = X, 1.0
        A[1::2, 4:7], A[1::2, 7] = X, 1.0
        A[0::2, 8:11] = -x[:, :1] * X
        A[1::2, 8:11] = -x[:, 1:] * X
        a = np.linalg.lstsq(A, x.reshape(-1), rcond=None)[0]
        out[t] = np.append(a, 1.0).reshape(3, 4)
    return out


# --------------------------------------------------------------------------------------------
# Kernel benchmark
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Kernel:
    """A kernel of eyebench, its peer and the scene they run on.

    ``setup(size, rng)`` builds the data of a work size of ``size`` points; ``run`` and
    ``peer_run`` map that data to arrays of the same shape; ``items(size)`` gives ``(n,
    points)``: the items (points, or DLT trials) and the points processed at that size.
    """

    name: str
    peer: str
    setup: Callable[[int, np.random.Generator], dict]
    run: Callable[[dict], np.ndarray]
    peer_run: Callable[[dict], np.ndarray]
    items: Callable[[int], tuple[int, int]] = lambda size: (size, size)


def _dlt_items(size: int) -> tuple[int, int]:
    """Trials of :data:`DLT_POINTS` points, or one trial of ``size`` (>= 6) points below that."""
    if size < DLT_POINTS:
        points = max(size, paper.fixed.MIN_DLT_POINTS)
        return 1, points
    trials = size // DLT_POINTS
    return trials, trials * DLT_POINTS


def _dlt_setup(size: int, rng: np.random.Generator) -> dict:
    trials, points = _dlt_items(size)
    return dlt_scene(trials, rng, points // trials)


def _kernels() -> list[Kernel]:
    kernels = [
        Kernel(
            "triangulate",
            "cv2.triangulatePoints",
            stereo_scene,
            lambda d: paper.triangulate(d["P1"], d["P2"], d["uv1"], d["uv2"]),
            lambda d: triangulate_cv(d["P1"], d["P2"], d["uv1"], d["uv2"]),
        ),
        Kernel(
            "backproject",
            "cv2.undistortPoints + ray-plane cut",
            plane_scene,
            lambda d: paper.backproject(d["cam"], d["uv"], "z", 0.0, "corrected"),
            lambda d: backproject_cv(d["K"], d["cam2base_cv"], d["uv"], "z", 0.0),
        ),
        Kernel(
            "dlt_calibrate",
            f"loop over trials of np.linalg.lstsq ({DLT_POINTS} points per trial)",
            _dlt_setup,
            lambda d: paper.dlt_calibrate(d["points"], d["uv"]),
            lambda d: dlt_loop(d["points"], d["uv"]),
            _dlt_items,
        ),
    ]
    kernels.append(lindstrom_kernel())
    return kernels


def lindstrom_kernel() -> Kernel:
    """Lindstrom's niter2 + linear against cv2.correctMatches + linear (issue 13).

    Both sides correct the same noisy correspondences (0.5 px) with the same F and triangulate
    the corrected pixels with ``cv2.triangulatePoints``; only the correction differs.
    """

    def setup(n: int, rng: np.random.Generator) -> dict:
        d = stereo_scene(n, rng)
        d["uv1"] = d["uv1"] + rng.normal(0.0, 0.5, d["uv1"].shape)
        d["uv2"] = d["uv2"] + rng.normal(0.0, 0.5, d["uv2"].shape)
        d["F"] = baselines.fundamental_from_projections(d["P1"], d["P2"])
        return d

    def ours(d: dict) -> np.ndarray:
        c1, c2, _ = baselines.lindstrom_niter2(d["F"], d["uv1"], d["uv2"])
        return triangulate_cv(d["P1"], d["P2"], c1, c2)

    def peer(d: dict) -> np.ndarray:
        c1, c2 = cv2.correctMatches(d["F"], d["uv1"][None], d["uv2"][None])
        return triangulate_cv(d["P1"], d["P2"], c1[0], c2[0])

    return Kernel("lindstrom", "cv2.correctMatches + cv2.triangulatePoints", setup, ours, peer)


def time_pair(
    f: Callable[[], object], g: Callable[[], object], repeats: int
) -> tuple[float, float]:
    """Median wall times (s per call) of ``f`` and ``g`` over ``repeats`` alternating runs.

    One warm-up run of each comes first. Calls that take less than :data:`MIN_RUN_S` are
    repeated within a run, the same number of times for both, so that a run lasts at least that
    long; pairs of fast runs are repeated more than ``repeats`` times, until they take about
    :data:`SMALL_TOTAL_S` (at most :data:`MAX_REPEATS` runs). Alternating keeps a change of
    load on a shared machine from favouring either side.
    """
    if repeats < 1:
        raise ValueError(f"repeats: expected at least 1, got {repeats}")
    t0 = time.perf_counter()
    f()
    t1 = time.perf_counter()
    g()
    t2 = time.perf_counter()
    number = max(1, int(np.ceil(MIN_RUN_S / max(min(t1 - t0, t2 - t1), 1e-7))))
    pair_s = number * max(t2 - t0, 1e-7)
    runs = max(repeats, min(MAX_REPEATS, int(SMALL_TOTAL_S / pair_s)))
    tf, tg = [], []
    for _ in range(runs):
        t0 = time.perf_counter()
        for _ in range(number):
            f()
        t1 = time.perf_counter()
        for _ in range(number):
            g()
        t2 = time.perf_counter()
        tf.append((t1 - t0) / number)
        tg.append((t2 - t1) / number)
    return float(np.median(tf)), float(np.median(tg))


def bench_kernels(
    rng: np.random.Generator,
    sizes: Sequence[int] = SIZES,
    repeats: int = 5,
    kernels: Sequence[str] | None = None,
    log: Callable[[str], None] = print,
) -> pd.DataFrame:
    """Time every kernel against its peer at every work size.

    Parameters
    ----------
    rng : numpy.random.Generator
        Draws the scenes.
    sizes : sequence of int
        Work sizes in points (a DLT item is a trial of :data:`DLT_POINTS` points, so its n is
        ``size // DLT_POINTS`` trials; below :data:`DLT_POINTS`, one trial of ``size`` points).
    repeats : int
        Timed runs per measurement (the median is kept), >= 1; one warm-up run comes first.
    kernels : sequence of str or None
        Names of the kernels to run (default: all).

    Returns
    -------
    pandas.DataFrame
        Columns :data:`KERNEL_COLUMNS`, one row per (kernel, n).
    """
    rows = []
    for kernel in _kernels():
        if kernels is not None and kernel.name not in kernels:
            continue
        for size in sizes:
            n, points = kernel.items(int(size))
            data = kernel.setup(int(size), rng)
            ours, theirs = kernel.run(data), kernel.peer_run(data)
            diff = float(np.max(np.abs(np.asarray(ours) - np.asarray(theirs))))
            t_ours, t_peer = time_pair(
                functools.partial(kernel.run, data),
                functools.partial(kernel.peer_run, data),
                repeats,
            )
            rows.append(
                [kernel.name, n, points, t_ours, kernel.peer, t_peer, t_ours / t_peer, diff]
            )
            log(
                f"{kernel.name:>24} n={n:>8} points={points:>8}  eyebench {t_ours:.3e} s  "
                f"peer {t_peer:.3e} s  ratio {t_ours / t_peer:6.3f}  max|diff| {diff:.2e}"
            )
    return pd.DataFrame(rows, columns=KERNEL_COLUMNS)


def check_targets(table: pd.DataFrame) -> pd.DataFrame:
    """The speed targets: issue 6's at the largest n, issue 12's (ratio <= 1) at every n.

    (Issue 13's Lindstrom kernel has a target at the largest n only, :data:`TARGETS`.)

    Returns one row per (kernel, target): ``kernel, scope, n, ratio, target, met``, where
    ``scope`` is "largest n" (``n`` that size) or "every n" (``n`` the size of the worst ratio).
    """
    rows = []
    for name, limit in TARGETS.items():
        sub = table[table["kernel"] == name]
        if len(sub):
            last = sub.loc[sub["n"].idxmax()]
            rows.append(
                [
                    name,
                    "largest n",
                    int(last["n"]),
                    float(last["ratio"]),
                    limit,
                    bool(last["ratio"] <= limit),
                ]
            )
            if name not in EVERY_SIZE_KERNELS:
                continue
            worst = sub.loc[sub["ratio"].idxmax()]
            rows.append(
                [
                    name,
                    "every n",
                    int(worst["n"]),
                    float(worst["ratio"]),
                    EVERY_SIZE_TARGET,
                    bool(worst["ratio"] <= EVERY_SIZE_TARGET),
                ]
            )
    return pd.DataFrame(rows, columns=["kernel", "scope", "n", "ratio", "target", "met"])


def plot_throughput(table: pd.DataFrame, path: Path) -> None:
    """Throughput (points per second) against the points processed, log-log; and the ratio.

    Top row: one panel per kernel, eyebench and its peer. Bottom row: eyebench's time over the
    peer's at each size, with the line of parity (1.0: the target of issue 12 at every size).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    names = list(dict.fromkeys(table["kernel"]))
    fig, axes = plt.subplots(
        2,
        len(names),
        figsize=(4.8 * len(names), 6.6),
        squeeze=False,
        sharex="col",
        gridspec_kw={"height_ratios": [3, 2]},
    )
    for col, name in enumerate(names):
        ax, rax = axes[0, col], axes[1, col]
        sub = table[table["kernel"] == name].sort_values("points")
        work = sub["points"].to_numpy()
        ax.loglog(work, work / sub["eyebench_s"], "o-", label=f"eyebench {name}")
        ax.loglog(work, work / sub["peer_s"], "s--", label=sub["peer"].iloc[0])
        ax.set_title(name)
        ax.set_ylabel("points per second")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
        rax.loglog(work, sub["ratio"], "o-", color="C2", label="eyebench / peer")
        rax.axhline(EVERY_SIZE_TARGET, color="k", lw=0.8, ls=":", label="parity (target)")
        rax.set_xlabel("points processed")
        rax.set_ylabel("eyebench time / peer time")
        low, high = float(sub["ratio"].min()), float(sub["ratio"].max())
        rax.set_ylim(min(0.1, low / 1.5), max(2.0, high * 1.5))
        rax.yaxis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
        rax.yaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        rax.grid(True, which="both", alpha=0.3)
        rax.legend(fontsize=7)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)


# --------------------------------------------------------------------------------------------
# Study timing
# --------------------------------------------------------------------------------------------


def time_study(
    root: Path,
    config: str = "configs/default.yaml",
    cores: Sequence[int] = (1, 2),
    timeout: float | None = None,
    log: Callable[[str], None] = print,
    cores_without_server: Sequence[int] = (2,),
) -> pd.DataFrame | None:
    """Wall and CPU time of the whole study run cold, once per core count.

    Each run is ``snakemake --configfile <config> --cores <c>`` in a fresh temporary copy of the
    workflow (no ``--config`` overrides; the user's ``results/`` is never touched): first as a
    user runs it (its jobs fork from the job server, :mod:`eyebench.jobserver`), then for
    ``cores_without_server`` with ``EYEBENCH_JOBSERVER=off`` (a process per job, as on a
    cluster). ``cpu_s`` is the user and system CPU time of the run and all its processes.

    Parameters
    ----------
    root : pathlib.Path
        The project root holding ``Snakefile``.
    config : str
        Config file, relative to ``root``.
    cores : sequence of int
        Core counts to time; the first is the reference of the speed-up.
    timeout : float or None, s
        Per run.
    log : callable
        Receives a line per run.
    cores_without_server : sequence of int
        Core counts to time again without the job server (empty: none).

    Returns
    -------
    pandas.DataFrame or None
        Columns :data:`STUDY_COLUMNS`; None (with a message) when there is no Snakefile yet.

    Raises
    ------
    RuntimeError
        A run failed (its last output lines are in the message).
    """
    root = Path(root)
    if not (root / "Snakefile").is_file():
        log(f"study timing skipped: no Snakefile in {root} (the pipeline is not there yet)")
        return None
    jobs = count_jobs(root, config, timeout)
    import resource

    rows = []
    runs = [(c, True) for c in cores] + [(c, False) for c in cores_without_server]
    for c, server in runs:
        env = {k: v for k, v in os.environ.items() if k != "EYEBENCH_JOBSERVER"}
        if not server:
            env["EYEBENCH_JOBSERVER"] = "off"
        with tempfile.TemporaryDirectory(prefix="eyebench-bench-") as tmp:
            copy_workflow(Path(tmp), root)
            cmd = [snakemake_executable(), "--configfile", config, "--cores", str(c), "--quiet"]
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            t0 = time.perf_counter()
            proc = subprocess.run(
                cmd, cwd=tmp, capture_output=True, text=True, timeout=timeout, env=env
            )
            seconds = time.perf_counter() - t0
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            if proc.returncode != 0:
                tail = "\n".join((proc.stdout + proc.stderr).splitlines()[-30:])
                raise RuntimeError(f"study run with --cores {c} failed:\n{tail}")
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        rows.append([config, c, server, seconds, cpu, np.nan, jobs])
        how = "with the job server" if server else "without the job server"
        log(f"study {config} --cores {c} {how}: {seconds:.1f} s, {cpu:.0f} s CPU ({jobs} jobs)")
    table = pd.DataFrame(rows, columns=STUDY_COLUMNS)
    table["speedup"] = table["seconds"].iloc[0] / table["seconds"]
    return table


def count_jobs(root: Path, config: str, timeout: float | None = None) -> int:
    """Jobs of a cold run of the study: ``total`` of a dry run in a scratch copy (-1 if unknown)."""
    import re

    with tempfile.TemporaryDirectory(prefix="eyebench-bench-dry-") as tmp:
        copy_workflow(Path(tmp), Path(root))
        proc = subprocess.run(
            [snakemake_executable(), "--configfile", config, "-n"],
            cwd=tmp,
            capture_output=True,
            text=True,
            timeout=timeout,
        )
    found = re.findall(r"^total\s+(\d+)\s*$", proc.stdout + proc.stderr, flags=re.MULTILINE)
    return int(found[-1]) if proc.returncode == 0 and found else -1


# --------------------------------------------------------------------------------------------
# Command line
# --------------------------------------------------------------------------------------------


THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def _pin_threads(threads: int, argv: list[str], reexec: bool) -> None:
    """Run BLAS and OpenCV on ``threads`` threads (BLAS reads its variables at load: re-exec)."""
    if threads < 1:
        raise SystemExit(f"--threads: expected at least 1, got {threads}")
    want = str(threads)
    if reexec and any(os.environ.get(var) != want for var in THREAD_VARIABLES):
        env = {**os.environ, **dict.fromkeys(THREAD_VARIABLES, want)}
        os.execve(sys.executable, [sys.executable, "-m", "eyebench.bench", *argv], env)
    cv2.setNumThreads(threads)


def main(argv: Sequence[str] | None = None, reexec: bool = False) -> int:
    """``python -m eyebench.bench``: write kernels.csv, the figure and study.csv.

    With ``reexec`` (the command line), the process restarts itself once with the BLAS thread
    variables set, since BLAS reads them only when it is loaded.
    """
    parser = argparse.ArgumentParser(
        prog="python -m eyebench.bench", description=__doc__.split("\n")[0]
    )
    parser.add_argument("--out", default="results/benchmarks", help="output folder")
    parser.add_argument(
        "--sizes",
        type=int,
        nargs="+",
        default=list(SIZES),
        help="work sizes in points (default 10 .. 10^6)",
    )
    parser.add_argument("--repeats", type=int, default=5, help="timed runs per point (median kept)")
    parser.add_argument("--seed", type=int, default=20260601, help="seed of the benchmark scenes")
    parser.add_argument("--kernels", nargs="+", default=None, help="only these kernels")
    parser.add_argument("--no-kernels", action="store_true", help="skip the kernel benchmark")
    parser.add_argument("--no-study", action="store_true", help="skip the study timing")
    parser.add_argument(
        "--study-config",
        default="configs/default.yaml",
        help="config of the timed study, relative to --root",
    )
    parser.add_argument("--cores", type=int, nargs="+", default=[1, 2], help="core counts to time")
    parser.add_argument(
        "--cores-without-server",
        type=int,
        nargs="*",
        default=[2],
        help="core counts to time again with EYEBENCH_JOBSERVER=off (none: no such run)",
    )
    parser.add_argument("--root", default=".", help="project root (holding Snakefile)")
    parser.add_argument("--timeout", type=float, default=None, help="per study run, s")
    parser.add_argument(
        "--threads",
        type=int,
        default=1,
        help="threads of BLAS and OpenCV for both sides (default 1: per-core "
        "throughput, steadier on a shared machine)",
    )
    args = parser.parse_args(argv)
    _pin_threads(args.threads, sys.argv[1:] if argv is None else list(argv), reexec)
    if args.repeats < 5:
        print(f"note: --repeats {args.repeats} is below the 5 the benchmark table promises")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    if not args.no_kernels:
        table = bench_kernels(
            np.random.default_rng(args.seed),
            args.sizes,
            args.repeats,
            args.kernels,
        )
        table.to_csv(out / "kernels.csv", index=False)
        plot_throughput(table, out / "kernels_throughput.png")
        targets = check_targets(table)
        print(targets.to_string(index=False))
        print(f"wrote {out / 'kernels.csv'} and {out / 'kernels_throughput.png'}")
    if not args.no_study:
        study = time_study(
            Path(args.root),
            args.study_config,
            args.cores,
            args.timeout,
            cores_without_server=args.cores_without_server,
        )
        if study is not None:
            study.to_csv(out / "study.csv", index=False)
            print(study.to_string(index=False))
            print(f"wrote {out / 'study.csv'}")
    return 0


if __name__ == "__main__":
    sys.exit(main(reexec=True))
