# SPDX-License-Identifier: MIT
"""Devkit-style evaluation plots (top-view path, errors against length and speed) as PNG files.

A drive too short for KITTI's 100-800 m segments to make a curve is plotted over segment
lengths fitted to it instead, and says so in the plot's title and in the notes returned.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from cnnslam.evaluation.kitti import (
    SEG_LEN,
    SEG_SPEED,
    SEGMENT_LENGTHS_M,
    SPEED_BINS_M_S,
    SPEED_HALF_WIDTH_M_S,
    KittiResult,
    binned_errors,
    sequence_segments,
    trajectory_distances,
)
from cnnslam.io.atomic import atomic_write

if TYPE_CHECKING:
    from matplotlib.figure import Figure

log = logging.getLogger(__name__)

# Top-view axes: the camera frame has y down (ground plane x-z), the LiDAR frame z up (x-y).
TOP_VIEW_AXES = {"camera": (0, 2), "lidar": (0, 1)}
MIN_CURVE_BINS = 2  # fewer bins than this draw a lone point, not a curve
FITTED_LENGTHS = 8  # segment lengths fitted to a short drive, from 10 % to 80 % of it
FITTED_SPEED_BINS = 6
M_S_TO_KM_H = 3.6  # the devkit plots m/s bins in km/h

Table = dict[float, tuple[float, float, int]]  # bin -> (t_err %, r_err deg/100m, segments)


@dataclass
class ErrorCurves:
    """What the error plots draw: mean errors per segment length and per speed, and why they
    are not KITTI's bins when they are not."""

    per_length: Table
    per_speed: Table  # keys in m/s
    fitted: str = ""  # the plots' subtitle when the bins are fitted to the drive, else ""
    notes: list[str] = field(default_factory=list)


def _figure(size_in: tuple[float, float] = (6.0, 5.0)) -> Figure:
    # The Agg canvas on a bare Figure: no pyplot, so no global backend state is touched.
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size_in, dpi=100)
    FigureCanvasAgg(fig)
    return fig


def save_png(fig: Figure, path: str | Path) -> Path:
    """Write a figure as PNG atomically (temporary file in the same folder, then os.replace)."""
    path = Path(path)
    with atomic_write(path, "wb") as f:
        fig.savefig(f, format="png")
    log.info("wrote %s", path)
    return path


def plot_trajectory(
    path: str | Path, gt: np.ndarray, est: np.ndarray, frame: str = "camera", title: str = ""
) -> Path:
    """Top view of estimate and ground truth (x-z in the camera frame, x-y in the LiDAR frame)."""
    if frame not in TOP_VIEW_AXES:
        raise ValueError(f"frame {frame!r}: expected one of {', '.join(TOP_VIEW_AXES)}")
    a, b = TOP_VIEW_AXES[frame]
    names = "xyz"
    fig = _figure()
    ax = fig.add_subplot()
    # The estimate below, the ground truth dashed over it: neither hides the other.
    ax.plot(est[:, a, 3], est[:, b, 3], "-", color="tab:blue", lw=1.8, label="Estimate")
    ax.plot(gt[:, a, 3], gt[:, b, 3], "--", color="tab:red", lw=1.4, label="Ground Truth")
    ax.plot(gt[0, a, 3], gt[0, b, 3], "ks", ms=6, label="Sequence Start")
    ax.set_xlabel(f"{names[a]} [m]")
    ax.set_ylabel(f"{names[b]} [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best")
    if title:
        ax.set_title(title)
    return save_png(fig, path)


def _fitted_lengths(drive_m: float) -> list[float]:
    """FITTED_LENGTHS segment lengths from 10 % to 80 % of the drive, two significant digits."""
    raw = np.linspace(0.1, 0.8, FITTED_LENGTHS) * drive_m
    return sorted({float(f"{L:.2g}") for L in raw if L > 0})


def _speed_table(segments: np.ndarray) -> Table:
    """The devkit's 2 m/s speed bins, or, where the drive's speeds fill fewer than two of them,
    bins fitted to the range of its segments' speeds."""
    table = binned_errors(segments, SEG_SPEED, SPEED_BINS_M_S, SPEED_HALF_WIDTH_M_S)
    if len(table) >= MIN_CURVE_BINS or not len(segments):
        return table
    lo, hi = float(segments[:, SEG_SPEED].min()), float(segments[:, SEG_SPEED].max())
    if hi - lo < 1e-3 * max(hi, 1.0):  # one speed: a curve against speed has no meaning
        return table
    centres = np.linspace(lo, hi, FITTED_SPEED_BINS)
    return binned_errors(segments, SEG_SPEED, centres, 0.5 * (centres[1] - centres[0]) * 1.0001)


def error_curves(gt: np.ndarray, est: np.ndarray, result: KittiResult) -> ErrorCurves:
    """The devkit's per-length and per-speed bins of result when they make curves; for a drive
    too short for that, the same errors over segment lengths fitted to the drive."""
    curves = ErrorCurves(dict(result.per_length), dict(result.per_speed))
    if len(curves.per_length) < MIN_CURVE_BINS:
        curves = _fitted_curves(gt, est)
    if curves.per_length and len(curves.per_speed) < MIN_CURVE_BINS:
        curves.notes.append(
            "the drive's speeds fill fewer than two speed bins: no plot against speed"
        )
    return curves


def _fitted_curves(gt: np.ndarray, est: np.ndarray) -> ErrorCurves:
    """Errors over segment lengths fitted to a short drive, a segment from every frame."""
    drive_m = float(trajectory_distances(gt)[-1]) if len(gt) > 1 else 0.0
    lengths = _fitted_lengths(drive_m)
    segments = sequence_segments(gt, est, lengths, step_frames=1) if lengths else np.zeros((0, 5))
    curves = ErrorCurves(
        per_length=binned_errors(segments, SEG_LEN, lengths, 1e-6 * max(drive_m, 1.0)),
        per_speed=_speed_table(segments),
    )
    if len(curves.per_length) < MIN_CURVE_BINS:
        curves.notes.append(f"{len(gt)} poses over {drive_m:.1f} m: too few for error plots")
        curves.per_length, curves.per_speed = {}, {}
        return curves
    span = f"{min(curves.per_length):g}-{max(curves.per_length):g} m"
    kitti_span = f"{min(SEGMENT_LENGTHS_M):g}-{max(SEGMENT_LENGTHS_M):g} m"
    curves.fitted = (
        f"segments of {span} fitted to a {drive_m:.0f} m drive, not KITTI's {kitti_span}"
    )
    curves.notes.append(
        f"the error plots use segments of {span}, one from every frame: KITTI's {kitti_span} "
        f"make no curve on a {drive_m:.0f} m drive"
    )
    return curves


def _curve(
    path: Path, x: np.ndarray, y: np.ndarray, xlabel: str, ylabel: str, subtitle: str
) -> Path:
    fig = _figure((5.0, 4.0))
    ax = fig.add_subplot()
    ax.plot(x, y, "o-", color="tab:blue", lw=1.5, ms=4)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_ylim(bottom=0.0)
    ax.grid(True, alpha=0.3)
    if subtitle:
        ax.set_title(subtitle, fontsize=8)
    fig.tight_layout()
    return save_png(fig, path)


def plot_error_curves(
    out_dir: str | Path,
    gt: np.ndarray,
    est: np.ndarray,
    result: KittiResult,
    name: str = "eval",
) -> tuple[list[Path], list[str]]:
    """The devkit's four error plots, t/r error against length (tl, rl) and speed (tv, rv), as
    curves also for a short drive (error_curves); returns the files written and the notes that
    say what was plotted instead or left out."""
    out_dir = Path(out_dir)
    curves = error_curves(gt, est, result)
    written = []
    for table, suffix, xlabel, x_scale in (
        (curves.per_length, "l", "Segment Length [m]", 1.0),
        (curves.per_speed, "v", "Speed [km/h]", M_S_TO_KM_H),
    ):
        if len(table) < MIN_CURVE_BINS:
            continue
        x = np.array(list(table)) * x_scale
        t = np.array([v[0] for v in table.values()])
        r = np.array([v[1] for v in table.values()])
        for y, kind, ylabel in (
            (t, "t", "Translation Error [%]"),
            (r, "r", "Rotation Error [deg/100m]"),
        ):
            written.append(
                _curve(out_dir / f"{name}_{kind}{suffix}.png", x, y, xlabel, ylabel, curves.fitted)
            )
    return written, curves.notes
