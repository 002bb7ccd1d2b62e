# SPDX-License-Identifier: MIT
"""Pictures of a mapping run (matplotlib, imported lazily so the core never needs it)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np


def top_view(
    path: str | Path,
    poses: np.ndarray,
    map_xyz: np.ndarray | None = None,
    gt_poses: np.ndarray | None = None,
) -> None:
    """A top view (x-y) of the map coloured by height, with the trajectory (and ground truth)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = Path(path)
    fig, ax = plt.subplots(figsize=(9, 9), dpi=110)
    if map_xyz is not None and len(map_xyz):
        # The map as an image of the highest point per cell: as clear as a scatter of every
        # point, and milliseconds instead of seconds for millions of points.
        xy = map_xyz[:, :2].astype(np.float64)
        lo_xy, hi_xy = xy.min(axis=0), xy.max(axis=0)
        cell = max(float((hi_xy - lo_xy).max()) / 1200.0, 0.05)
        ij = ((xy - lo_xy) / cell).astype(np.int64)
        shape = (int(ij[:, 1].max()) + 1, int(ij[:, 0].max()) + 1)
        flat = ij[:, 1] * shape[1] + ij[:, 0]
        top = np.full(shape[0] * shape[1], -np.inf)
        np.maximum.at(top, flat, map_xyz[:, 2].astype(np.float64))
        top = np.where(np.isfinite(top), top, np.nan).reshape(shape)
        lo, hi = np.nanpercentile(top, [2, 98])
        extent = (lo_xy[0], lo_xy[0] + shape[1] * cell, lo_xy[1], lo_xy[1] + shape[0] * cell)
        ax.imshow(
            top, origin="lower", extent=extent, cmap="viridis", vmin=lo, vmax=hi,
            interpolation="nearest",
        )  # fmt: skip
    if gt_poses is not None:
        ax.plot(gt_poses[:, 0, 3], gt_poses[:, 1, 3], "k--", lw=1.2, label="ground truth")
    ax.plot(poses[:, 0, 3], poses[:, 1, 3], "r-", lw=1.5, label="cnnslam")
    ax.plot(poses[0, 0, 3], poses[0, 1, 3], "go", ms=6, label="start")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"map and trajectory, top view ({len(poses)} scans)")
    ax.legend(loc="best")
    ax.grid(True, lw=0.3)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp.png")
    fig.savefig(tmp, bbox_inches="tight")
    plt.close(fig)
    os.replace(tmp, path)
