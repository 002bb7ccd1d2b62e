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
    max_points: int = 400_000,
) -> None:
    """A top view (x-y) of the map coloured by height, with the trajectory (and ground truth)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path = Path(path)
    fig, ax = plt.subplots(figsize=(9, 9), dpi=110)
    if map_xyz is not None and len(map_xyz):
        step = max(1, len(map_xyz) // max_points)
        pts = map_xyz[::step]
        z = pts[:, 2]
        lo, hi = np.percentile(z, [2, 98])
        ax.scatter(
            pts[:, 0],
            pts[:, 1],
            c=z,
            s=0.2,
            cmap="viridis",
            vmin=lo,
            vmax=hi,
            linewidths=0,
            rasterized=True,
        )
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
