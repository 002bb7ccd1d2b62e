# SPDX-License-Identifier: MIT
"""Devkit-style evaluation plots (top-view path, errors against length and speed) as PNG files."""

from __future__ import annotations

import logging
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from cnnslam.evaluation.kitti import MIN_SEGMENTS_PER_BIN, KittiResult
from cnnslam.io.atomic import atomic_write

if TYPE_CHECKING:
    from matplotlib.figure import Figure

log = logging.getLogger(__name__)

# Top-view axes: the camera frame has y down (ground plane x-z), the LiDAR frame z up (x-y).
TOP_VIEW_AXES = {"camera": (0, 2), "lidar": (0, 1)}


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
    ax.plot(gt[:, a, 3], gt[:, b, 3], "r-", lw=1.5, label="Ground Truth")
    ax.plot(est[:, a, 3], est[:, b, 3], "b-", lw=1.5, label="Estimate")
    ax.plot(gt[0, a, 3], gt[0, b, 3], "ks", ms=6, label="Sequence Start")
    ax.set_xlabel(f"{names[a]} [m]")
    ax.set_ylabel(f"{names[b]} [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best")
    if title:
        ax.set_title(title)
    return save_png(fig, path)


def _curve(path: Path, x: np.ndarray, y: np.ndarray, xlabel: str, ylabel: str) -> Path:
    fig = _figure((5.0, 4.0))
    ax = fig.add_subplot()
    ax.plot(x, y, "bo-", lw=1.5, ms=4)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_ylim(bottom=0.0)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return save_png(fig, path)


def plot_error_curves(out_dir: str | Path, result: KittiResult, name: str = "eval") -> list[Path]:
    """The devkit's four error plots: t/r error against length (tl, rl) and speed (tv, rv)."""
    out_dir = Path(out_dir)
    written = []
    for table, suffix, xlabel, x_scale in (
        (result.per_length, "l", "Path Length [m]", 1.0),
        (result.per_speed, "v", "Speed [km/h]", 3.6),  # devkit plots m/s bins in km/h
    ):
        if not table:
            log.warning("no %s bin has %d segments: no plot", suffix, MIN_SEGMENTS_PER_BIN)
            continue
        x = np.array(list(table)) * x_scale
        t = np.array([v[0] for v in table.values()])
        r = np.array([v[1] for v in table.values()])
        written.append(
            _curve(out_dir / f"{name}_t{suffix}.png", x, t, xlabel, "Translation Error [%]")
        )
        written.append(
            _curve(out_dir / f"{name}_r{suffix}.png", x, r, xlabel, "Rotation Error [deg/100m]")
        )
    return written
