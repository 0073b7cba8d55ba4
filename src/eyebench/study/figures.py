"""Figures of the study, drawn from the summary tables (never re-running an experiment).

One colour, marker and line style per method across every figure: :data:`METHOD_STYLE`,
keyed by the label ``method`` or ``method/variant`` (:func:`eyebench.study.aggregate
.method_label`). The Cramer-Rao bound is a dashed black line.
"""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.colors import LogNorm  # noqa: E402

from eyebench.study import registry  # noqa: E402
from eyebench.study.aggregate import method_label, read_summary  # noqa: E402
from eyebench.study.tidy import atomic_write, verify_checksum  # noqa: E402

#: label -> matplotlib style; the same method has the same look in every figure.
METHOD_STYLE: dict[str, dict] = {
    "paper/printed": {
        "color": "#d62728",
        "marker": "v",
        "linestyle": "-",
        "label": "paper, as printed",
    },
    "paper/corrected": {
        "color": "#ff7f0e",
        "marker": "o",
        "linestyle": "-",
        "label": "paper, corrected",
    },
    "paper/corrected_psi0": {
        "color": "#9467bd",
        "marker": "s",
        "linestyle": "-",
        "label": "paper, corrected, psi = 0 (eq. 2-1)",
    },
    "paper": {
        "color": "#d62728",
        "marker": "v",
        "linestyle": "-",
        "label": "paper (a34 = 1 DLT / eq. 3-2)",
    },
    "opencv": {"color": "#1f77b4", "marker": "^", "linestyle": "-", "label": "OpenCV"},
    "normalized": {"color": "#2ca02c", "marker": "D", "linestyle": "-", "label": "normalised DLT"},
    "gold": {
        "color": "#8c564b",
        "marker": "P",
        "linestyle": "-",
        "label": "gold standard (DLT + LM)",
    },
    "midpoint": {"color": "#e377c2", "marker": "X", "linestyle": "-", "label": "midpoint"},
    "optimal": {
        "color": "#17becf",
        "marker": "*",
        "linestyle": "-",
        "label": "optimal (Hartley-Sturm)",
    },
    "mid2": {"color": "#bcbd22", "marker": "<", "linestyle": "-", "label": "mid2 (Lee & Civera)"},
    "wmid2": {"color": "#9edae5", "marker": ">", "linestyle": "-", "label": "wmid2 (Lee & Civera)"},
    "lindstrom": {
        "color": "#393b79",
        "marker": "d",
        "linestyle": "-",
        "label": "Lindstrom (niter2)",
    },
    # mrcal's implementations of the same methods: dotted over ours, hollow markers
    "mrcal/mid2": {
        "color": "#bcbd22",
        "marker": "<",
        "linestyle": ":",
        "markerfacecolor": "none",
        "label": "mrcal mid2",
    },
    "mrcal/wmid2": {
        "color": "#9edae5",
        "marker": ">",
        "linestyle": ":",
        "markerfacecolor": "none",
        "label": "mrcal wmid2",
    },
    "mrcal/lindstrom": {
        "color": "#393b79",
        "marker": "d",
        "linestyle": ":",
        "markerfacecolor": "none",
        "label": "mrcal Lindstrom",
    },
    "true": {
        "color": "#7f7f7f",
        "marker": "h",
        "linestyle": "-",
        "label": "exact P (measurement noise only)",
    },
    "crlb": {"color": "black", "marker": "", "linestyle": "--", "label": "Cramer-Rao bound"},
    # rows describing the scene (covered_radius), not a method's error
    "scene": {"color": "#bcbd22", "marker": ".", "linestyle": ":", "label": "scene"},
    # the hand-eye study's methods (OpenCV calibrateHandEye / calibrateRobotWorldHandEye)
    "TSAI": {"color": "#1f77b4", "marker": "o", "linestyle": "-", "label": "TSAI"},
    "PARK": {"color": "#ff7f0e", "marker": "s", "linestyle": "-", "label": "PARK"},
    "HORAUD": {"color": "#2ca02c", "marker": "^", "linestyle": "-", "label": "HORAUD"},
    "ANDREFF": {"color": "#d62728", "marker": "v", "linestyle": "-", "label": "ANDREFF"},
    "DANIILIDIS": {"color": "#9467bd", "marker": "D", "linestyle": "-", "label": "DANIILIDIS"},
    "SHAH": {"color": "#8c564b", "marker": "P", "linestyle": "--", "label": "SHAH (robot-world)"},
    "LI": {"color": "#e377c2", "marker": "X", "linestyle": "--", "label": "LI (robot-world)"},
    "REPROJ(PARK)": {
        "color": "#000000",
        "marker": "h",
        "linestyle": "-",
        "label": "REPROJ(PARK) (reprojection refinement)",
    },
    "oracle": {
        "color": "#7f7f7f",
        "marker": "*",
        "linestyle": ":",
        "label": "oracle (true intrinsics and mount)",
    },
}

SWEEP_LABEL = {
    "sigma_px": ("pixel noise sigma", "px"),
    "psi_deg": ("camera roll psi", "deg"),
    "lens_distance_mm": ("lens distance from the base origin", "mm"),
    "known_error_mm": ("error in the known coordinate (sigma)", "mm"),
    "joint_sigma_deg": ("joint-angle noise (sigma)", "deg"),
    "k1": ("lens k1 (other terms the camera's), unmodelled by the paper", "1"),
    "dist_scale": ("factor on the camera's real lens distortion", "1"),
    "n_points": ("calibration points", "count"),
    "origin_depth_mm": ("signed depth of the world origin", "mm"),
    "unit_scale": ("world units per mm (1: mm, 0.001: m)", "1/mm"),
    "convergence_deg": ("convergence angle of the optical axes", "deg"),
    "distance_mm": ("working distance", "mm"),
    "axis_cone_deg": ("half-angle of the cone of rotation axes", "deg"),
}

METRIC_LABEL = {
    "err3d_mm": "RMS 3D error (mm)",
    "err3d_spatial_mm": "RMS 3D error, spatial seam (mm)",
    "reproj_px": "RMS reprojection error, held-out (px)",
    "covered_radius": "reach of the points in the image (1 = a corner)",
}

#: values below this are exact up to rounding; on a log axis they are drawn at the floor
EXACT = 1e-9

plt.rcParams.update({"font.size": 11, "axes.grid": True, "grid.alpha": 0.3, "figure.dpi": 110})


def style(method: str, variant: str) -> dict:
    """Matplotlib keywords of a method (KeyError for an unknown method: add it to the dict)."""
    return dict(METHOD_STYLE[method_label(method, variant)])


def _x_scale(ax, x: np.ndarray, sweep: str) -> None:
    x = np.asarray(x, dtype=float)
    if sweep in ("origin_depth_mm", "lens_distance_mm", "k1", "dist_scale") and np.any(x <= 0):
        positive = np.abs(x[x != 0])
        if positive.size and positive.max() / positive.min() > 30:
            ax.set_xscale("symlog", linthresh=float(positive.min()))
    elif np.all(x > 0) and x.max() / x.min() > 30:
        ax.set_xscale("log")


def _y_log(values: np.ndarray) -> bool:
    v = values[np.isfinite(values) & (values > EXACT)]
    return v.size > 1 and v.max() / v.min() > 30


def _plot_metric(ax, sub: pd.DataFrame, sweep: str, metric: str) -> None:
    ylog = _y_log(sub["rmse"].to_numpy())
    floor = None
    if ylog:
        v = sub["rmse"].to_numpy()
        floor = 0.3 * v[np.isfinite(v) & (v > EXACT)].min()
    exact_drawn = False
    for (method, variant), g in sub.groupby(["method", "variant"], sort=False):
        g = g.sort_values("x")
        st = style(method, variant)
        y = g["rmse"].to_numpy(dtype=float)
        lo, hi = g["rmse_lo"].to_numpy(dtype=float), g["rmse_hi"].to_numpy(dtype=float)
        exact = y < EXACT
        if floor is not None:
            y, lo, hi = (np.where(a < EXACT, floor, a) for a in (y, lo, hi))
        ax.plot(g["x"], y, markersize=6, linewidth=1.6, **st)
        if floor is not None and exact.any() and method != "crlb":
            # exact results (zero error up to rounding) cannot sit on a log axis: open markers
            ax.plot(
                g["x"][exact],
                y[exact],
                linestyle="none",
                marker=st["marker"] or "o",
                markersize=9,
                markerfacecolor="white",
                markeredgecolor=st["color"],
            )
            exact_drawn = True
        if method != "crlb":
            ax.fill_between(g["x"], lo, hi, color=st["color"], alpha=0.18, linewidth=0)
    if ylog:
        ax.set_yscale("log")
    if exact_drawn:
        ax.text(
            0.02,
            0.02,
            "open markers: exact (< 1e-9), drawn at the axis floor",
            transform=ax.transAxes,
            fontsize=8,
            color="#555555",
        )
    _x_scale(ax, sub["x"].to_numpy(), sweep)
    name, unit = SWEEP_LABEL.get(sweep, (sweep, ""))
    ax.set_xlabel(f"{name} ({unit})")
    ax.set_ylabel(METRIC_LABEL.get(metric, metric))


def sweep_figure(summary_csv: str | os.PathLike, sweep: str, out: str | os.PathLike) -> None:
    """Error against one swept parameter: one panel per metric, plus failures and efficiency.

    RMSE with its 95 % bootstrap band per method; extra panels: the failure rate (if any method
    failed in the sweep) and the efficiency RMSE / CRLB (if the study has a bound).

    Parameters
    ----------
    summary_csv : path-like
        A study summary table (:func:`eyebench.study.aggregate.study_tables`).
    sweep : str
        The swept parameter.
    out : path-like
        PNG file.
    """
    s = read_summary(summary_csv)
    # the scene rows (how far the points reach in the image) are no error: the findings quote them
    s = s[(s["sweep"] == sweep) & (s["method"] != "scene")]
    if s.empty:
        raise ValueError(f"sweep_figure: no rows for sweep {sweep!r} in {summary_csv}")
    study = str(s["study"].iloc[0])
    metrics = list(dict.fromkeys(s["metric"]))
    methods = s[s["method"] != "crlb"]
    extra = []
    if (methods["failure_rate"] > 0).any():
        extra.append("failure")
    if methods["efficiency"].notna().any():
        extra.append("efficiency")
    n_panels = len(metrics) + len(extra)
    ncols = 2 if n_panels == 4 else n_panels
    nrows = int(np.ceil(n_panels / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(5.6 * ncols, 4.2 * nrows + 0.6), squeeze=False)
    axes = axes.ravel()
    for ax, metric in zip(axes, metrics, strict=False):
        _plot_metric(ax, s[s["metric"] == metric], sweep, metric)
    name, unit = SWEEP_LABEL.get(sweep, (sweep, ""))
    main = methods[methods["metric"] == metrics[0]]
    for ax, kind in zip(axes[len(metrics) :], extra, strict=True):
        for (method, variant), g in main.groupby(["method", "variant"], sort=False):
            g = g.sort_values("x")
            col = "failure_rate" if kind == "failure" else "efficiency"
            y = g[col].to_numpy(dtype=float) * (100.0 if kind == "failure" else 1.0)
            ax.plot(g["x"], y, markersize=6, linewidth=1.6, **style(method, variant))
        _x_scale(ax, main["x"].to_numpy(), sweep)
        ax.set_xlabel(f"{name} ({unit})")
        if kind == "failure":
            ax.set_ylabel(f"failed trials, {METRIC_LABEL.get(metrics[0], metrics[0])[:-5]} (%)")
            ax.set_ylim(-3, 103)
        else:
            eff = main["efficiency"].to_numpy(dtype=float)
            if _y_log(eff):
                ax.set_yscale("log")
            ax.axhline(1.0, color="black", linestyle="--", linewidth=1)
            ax.set_ylabel(f"RMSE / CRLB, {metrics[0]}")
    handles, labels = [], []
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    fig.legend(handles, labels, loc="lower center", ncol=min(len(labels), 4), frameon=False)
    fig.suptitle(f"{registry.study(study).title}: error against {name}")
    rows = int(np.ceil(len(labels) / 4))
    fig.tight_layout(rect=(0, 0.07 * rows / nrows, 1, 1))
    _save(fig, out)


def _save(fig, out: str | os.PathLike) -> None:
    """Save a figure as PNG atomically and close it."""
    atomic_write(Path(out), lambda tmp: fig.savefig(tmp, format="png"))
    plt.close(fig)


def printed_vs_corrected(summary_csv: str | os.PathLike, out: str | os.PathLike) -> None:
    """The printed formula against the corrected one as the lens moves off the base origin.

    Left: RMSE of both variants (and the bound) against the lens distance; right: their ratio.
    """
    s = read_summary(summary_csv)
    s = s[(s["sweep"] == "lens_distance_mm") & (s["metric"] == "err3d_mm")]
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.4))
    for key in (("paper", "printed"), ("paper", "corrected"), ("crlb", "")):
        g = s[(s["method"] == key[0]) & (s["variant"] == key[1])].sort_values("x")
        if g.empty:  # left out by the config's eye_in_hand.methods
            continue
        st = style(*key)
        ax1.plot(g["x"], g["rmse"], markersize=6, **st)
        if key[0] != "crlb":
            ax1.fill_between(g["x"], g["rmse_lo"], g["rmse_hi"], color=st["color"], alpha=0.2)
    p = s[(s["method"] == "paper") & (s["variant"] == "printed")].set_index("x")["rmse"]
    c = s[(s["method"] == "paper") & (s["variant"] == "corrected")].set_index("x")["rmse"]
    ratio = (p / c).sort_index()
    if p.empty or c.empty:
        ax2.text(
            0.5,
            0.75,
            "paper/printed or paper/corrected\nis not run by this config\n(eye_in_hand.methods)",
            transform=ax2.transAxes,
            ha="center",
            va="center",
            bbox={"facecolor": "white", "edgecolor": "0.6"},
        )
    ax2.plot(
        ratio.index, ratio.to_numpy(), color=METHOD_STYLE["paper/printed"]["color"], marker="v"
    )
    ax2.axhline(1.0, color="black", linestyle="--", linewidth=1)
    for ax in (ax1, ax2):
        _x_scale(ax, s["x"].to_numpy(), "lens_distance_mm")
        ax.set_xlabel("lens distance from the base origin (mm)")
        ax.set_yscale("log")
    ax2.set_xlim(ax1.get_xlim())
    ax1.set_ylabel("RMS 3D error, planar seam (mm)")
    ax2.set_ylabel("RMSE printed / RMSE corrected")
    if ax1.get_legend_handles_labels()[0]:
        ax1.legend(frameon=False)
    fig.suptitle("Printed formula (line through the base origin) against the corrected ray")
    fig.tight_layout()
    _save(fig, out)


def psi_map_figure(map_parquet: str | os.PathLike, out: str | os.PathLike) -> None:
    """Error of the psi = 0 back-projection over the image, one panel per psi, log colours."""
    verify_checksum(map_parquet)
    df = pd.read_parquet(map_parquet)
    psis = sorted(df["psi_deg"].unique())
    fig, axes = plt.subplots(
        1, len(psis), figsize=(4.6 * len(psis) + 1.0, 3.9), squeeze=False, layout="constrained"
    )
    v = df["err_mm"].to_numpy()
    v = v[np.isfinite(v) & (v > 0)]
    norm = LogNorm(vmin=max(v.min(), v.max() * 1e-3), vmax=v.max())
    for ax, psi in zip(axes[0], psis, strict=True):
        g = df[df["psi_deg"] == psi]
        us, vs = np.sort(g["u"].unique()), np.sort(g["v"].unique())
        grid = g.pivot(index="v", columns="u", values="err_mm").loc[vs, us].to_numpy()
        im = ax.pcolormesh(
            us, vs, np.clip(grid, norm.vmin, None), norm=norm, cmap="viridis", shading="nearest"
        )
        cs = ax.contour(us, vs, grid, levels=[1.0, 3.0, 10.0, 30.0], colors="white", linewidths=0.8)
        ax.clabel(cs, fmt="%g mm", fontsize=8)
        ax.set_aspect("equal")
        ax.invert_yaxis()
        ax.set_title(f"psi = {psi:g} deg (max {np.nanmax(grid):.3g} mm)")
        ax.set_xlabel("u (px)")
        ax.set_ylabel("v (px)")
        ax.grid(False)
    fig.colorbar(im, ax=axes[0].tolist(), label="3D error of the psi = 0 back-projection (mm)")
    fig.suptitle("Error of eq. (2-1) (psi = 0) over the image, no noise, seam plane 450 mm away")
    _save(fig, out)


def scene_figure(
    out: str | os.PathLike,
    seed: int = 19900401,
    cameras: tuple[str, str, str] = ("kuka_hand", "heikkila_fixed", "stereo_left"),
) -> None:
    """3D view of the scenes: PUMA 560 with its hand camera and a seam, fixed cameras, rig.

    ``cameras``: the presets (:mod:`eyebench.scenes.presets`) of the hand camera, the fixed
    camera and the stereo rig (the default config's).
    """
    import pytransform3d.camera as pc
    from mpl_toolkits.mplot3d import Axes3D  # noqa: F401

    from eyebench import paper, scenes
    from eyebench.scenes import setups
    from eyebench.scenes.presets import camera_preset

    hand_intr, fixed_intr, rig_intr = (camera_preset(c).intrinsics for c in cameras)
    rng = np.random.default_rng(seed)
    q = setups.robot_pose(rng, np.deg2rad(5.0))
    scene = scenes.eye_in_hand_scene(rng, n=40, q=q, intr=hand_intr, seam_size=(1.0, 1.8))
    A = np.asarray(scenes.PUMA560.link_transforms(q))
    T = np.eye(4)
    joints = [T[:3, 3].copy()]
    for Ai in A:
        T = T @ Ai
        joints.append(T[:3, 3].copy())
    joints = np.array(joints)
    fig = plt.figure(figsize=(9, 7.5))
    ax = fig.add_subplot(projection="3d")
    ax.plot(
        *joints.T, color="#444444", linewidth=5, marker="o", markersize=6, label="PUMA 560 links"
    )
    ax.plot([0, 0], [0, 0], [-672, 0], color="#444444", linewidth=8)
    seam = np.asarray(scene.points)
    ax.plot(*seam.T, color="#d62728", linewidth=4, label="weld seam (z known)")
    hand = scene.camera
    mount = np.array([joints[-1], hand.lens_array])
    ax.plot(*mount.T, color="#ff7f0e", linewidth=3, alpha=0.7)
    seam_dist = float(np.mean((seam - hand.lens_array) @ scenes.optical_axis(hand)))
    cams = [("hand camera", hand, "#ff7f0e", seam_dist, hand_intr)]
    c1, c2 = setups.converging_rig({"convergence_deg": 30.0, "distance_mm": 1000.0}, rig_intr)
    fixed = setups.fixed_study_camera(fixed_intr)
    cams += [("fixed camera (DLT study)", fixed, "#1f77b4", 250.0, fixed_intr)]
    cams += [
        ("stereo pair (triangulation)", c1, "#2ca02c", 250.0, rig_intr),
        (None, c2, "#2ca02c", 250.0, rig_intr),
    ]
    for name, cam, color, dist, intr in cams:
        K, cam2base_cv = paper.opencv_from_paper(cam)
        pc.plot_camera(
            ax,
            M=K,
            cam2world=cam2base_cv,
            virtual_image_distance=dist,
            sensor_size=(intr.width, intr.height),
            c=color,
        )
        ax.scatter(*cam.lens_array, color=color, s=30, label=name)
    cube = (
        setups.CUBE_SIDE
        / 2.0
        * np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
    )
    for i in range(8):
        for j in range(i + 1, 8):
            if np.sum(cube[i] != cube[j]) == 1:
                ax.plot(*np.array([cube[i], cube[j]]).T, color="#1f77b4", linewidth=0.8, alpha=0.6)
    ax.scatter([0], [0], [0], color="black", marker="x", s=60, label="base origin")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_zlabel("z (mm)")
    pts = np.vstack([joints, seam, cube, *[c.lens_array[None] for _, c, _, _, _ in cams]])
    mid = (pts.max(axis=0) + pts.min(axis=0)) / 2
    span = (pts.max(axis=0) - pts.min(axis=0)).max() / 2 + 150
    ax.set_xlim(mid[0] - span, mid[0] + span)
    ax.set_ylim(mid[1] - span, mid[1] + span)
    ax.set_zlim(mid[2] - span, mid[2] + span)
    ax.view_init(elev=22, azim=-60)
    ax.legend(loc="upper left", fontsize=9, frameon=False)
    ax.set_title("Scenes: PUMA 560 hand camera over a seam; fixed cameras and calibration cube")
    fig.tight_layout()
    _save(fig, out)


def sweep_figures(
    summary_csv: str | os.PathLike, sweeps: list[str], out_dir: str | os.PathLike
) -> None:
    """:func:`sweep_figure` for every sweep of one study: ``<out_dir>/<sweep>.png``."""
    Path(out_dir).mkdir(parents=True, exist_ok=True)
    for sweep in sweeps:
        sweep_figure(summary_csv, sweep, Path(out_dir) / f"{sweep}.png")


#: axis labels of the hand-eye sweeps
HANDEYE_SWEEP_LABEL = {
    "calib_sigma_px": "chessboard corner noise sigma (px)",
    "meas_sigma_px": "seam pixel noise sigma (px)",
    "joint_sigma_deg": "joint-angle noise sigma (deg)",
    "n_poses": "number of calibration poses",
    "rot_spread_deg": "rotation spread of the calibration poses (deg)",
    "jitter_mm": "shift of the calibration poses (mm)",
    "known_error_mm": "error of the known seam height (mm)",
    "psi_deg": "range of the measurement camera's psi (deg)",
    "axis_cone_deg": "half-angle of the cone of rotation axes (deg)",
}
#: Panels of a hand-eye figure: (metric, variant, axis label).
HANDEYE_PANELS = (
    ("he_rot_deg", "", "hand-eye rotation\nerror (deg)"),
    ("he_trans_mm", "", "hand-eye translation\nerror (mm)"),
    ("seam_mm", "corrected", "seam error, corrected\nformula (mm)"),
)


def handeye_sweep_figure(summary: pd.DataFrame, sweep: str, path: str | os.PathLike) -> None:
    """Hand-eye errors, seam error and failure rate per method against one sweep (PNG).

    Medians over the trials that did not fail with their 95 % bootstrap bands, from the
    study's summary table, in the methods' :data:`METHOD_STYLE`.

    Parameters
    ----------
    summary : pandas.DataFrame
        The handeye study's summary table.
    sweep : str
        The sweep to plot (e.g. ``"rot_spread_deg"``, where TSAI's silent failure shows).
    path : path-like
    """
    d = summary[summary["sweep"] == sweep]
    he = d[d["metric"] == "he_rot_deg"]
    if he.empty:
        raise ValueError(f"handeye_sweep_figure: no hand-eye rows for sweep {sweep!r}")
    fig, axes = plt.subplots(4, 1, figsize=(6.6, 10.5), sharex=True)
    methods = list(dict.fromkeys(he["method"])) + (
        ["oracle"] if (d["method"] == "oracle").any() else []
    )
    for method in methods:
        st = style(method, "")
        for ax, (metric, variant, _) in zip(axes[:3], HANDEYE_PANELS, strict=True):
            g = d[(d["method"] == method) & (d["metric"] == metric) & (d["variant"] == variant)]
            g = g.sort_values("x")
            if g.empty or not np.isfinite(g["median"]).any():
                continue
            ax.plot(g["x"], g["median"], markersize=5, linewidth=1.4, **st)
            ax.fill_between(
                g["x"], g["median_lo"], g["median_hi"], color=st["color"], alpha=0.08, linewidth=0
            )
        rate = he[he["method"] == method].sort_values("x")
        if len(rate):
            axes[3].plot(rate["x"], 100.0 * rate["failure_rate"], markersize=5, linewidth=1.4, **st)
    for ax, (_, _, label) in zip(axes[:3], HANDEYE_PANELS, strict=True):
        ax.set_ylabel(f"median {label}", fontsize=9)
        ax.set_yscale("log")
    name = HANDEYE_SWEEP_LABEL.get(sweep, sweep)
    axes[3].set_ylabel("failed trials, %", fontsize=9)
    axes[3].set_xlabel(name)
    fig.suptitle(f"Hand-eye methods against the {name}", fontsize=10)
    x = np.unique(d["x"].to_numpy())
    if x.size > 2 and np.all(x > 0) and x.max() / x.min() > 20:
        axes[3].set_xscale("log")
    axes[3].set_ylim(-5.0, 105.0)
    handles, labels = {}, []
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
            handles.setdefault(lab, h)
    labels = list(handles)
    fig.legend(
        [handles[k] for k in labels], labels, loc="lower center", ncol=3, fontsize=8, frameon=False
    )
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    _save(fig, path)


def handeye_figures(
    summary_csv: str | os.PathLike, sweeps: list[str], out_dir: str | os.PathLike
) -> None:
    """:func:`handeye_sweep_figure` for every sweep but ``budget``: ``<out_dir>/<sweep>.png``."""
    summary = read_summary(summary_csv)
    Path(out_dir).mkdir(parents=True, exist_ok=True)
    for sweep in sweeps:
        if sweep != "budget":
            handeye_sweep_figure(summary, sweep, Path(out_dir) / f"{sweep}.png")


def budget_figure(table: pd.DataFrame, path: str | os.PathLike) -> None:
    """Stacked bars of the error-budget shares per method, one panel per budget (PNG).

    Parameters
    ----------
    table : pandas.DataFrame
        :func:`eyebench.handeye.budget_table`.
    path : path-like
        Destination image.
    """
    from eyebench.handeye.budget import SOURCE_LABELS

    budgets = list(dict.fromkeys(table["budget"]))
    fig, axes = plt.subplots(1, len(budgets), figsize=(6.0 * len(budgets), 5.6), squeeze=False)
    colours = dict(zip(SOURCE_LABELS, plt.get_cmap("tab10").colors, strict=False))
    for ax, budget in zip(axes[0], budgets, strict=True):
        sub = table[table["budget"] == budget]
        methods = list(dict.fromkeys(sub["method"]))
        shares = sub.pivot(index="method", columns="source", values="share").loc[methods]
        left = np.zeros(len(methods))
        for source in dict.fromkeys(sub["source"]):
            width = 100.0 * shares[source].fillna(0.0).to_numpy()
            ax.barh(methods, width, left=left, color=colours[source], label=SOURCE_LABELS[source])
            left += width
        totals = sub.groupby("method", sort=False)["total_rmse_mm"].first().loc[methods]
        for i, tot in enumerate(totals.to_numpy()):
            ax.text(101.0, i, f"{tot:.3g} mm", va="center", fontsize=8)
        ax.set_xlim(0.0, 120.0)
        ax.invert_yaxis()
        ax.set_xlabel("share of the summed mean squared seam error, %")
        ax.set_title(f"{budget} budget (right: RMS seam error, all sources on)", fontsize=9)
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2)
        ax.grid(False)
    fig.tight_layout()
    _save(fig, path)
