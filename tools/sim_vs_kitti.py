# SPDX-License-Identifier: MIT
"""Statistics of simulated HDL-64E scans side by side with real KITTI scans (table + PNG)."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from cnnslam.lidar.rings import kitti_rings_from_order
from cnnslam.lidar.sensors import get_sensor
from cnnslam.simulation.lidar import LidarSimulator
from cnnslam.simulation.motion import kitti_trajectory
from cnnslam.simulation.world import World

KITTI = Path(__file__).resolve().parents[1] / "../shared/data/kitti_odometry"
RANGE_BINS = np.arange(0.0, 122.0, 2.0)
INTENSITY_BINS = np.linspace(0.0, 1.0, 51)


def scan_stats(xyz: np.ndarray, intensity: np.ndarray, ring: np.ndarray) -> dict:
    """Per-ring counts, range and intensity histograms, empty share of a 64 x 360 (1 deg) grid."""
    r = np.linalg.norm(xyz, axis=1)
    az = np.floor(np.mod(np.degrees(np.arctan2(xyz[:, 1], xyz[:, 0])), 360.0)).astype(int) % 360
    grid = np.zeros((64, 360), bool)
    grid[np.clip(ring, 0, 63), az] = True
    return {
        "points": len(r),
        "ring_counts": np.bincount(np.clip(ring, 0, 63), minlength=64),
        "range_hist": np.histogram(r, RANGE_BINS)[0] / max(len(r), 1),
        "intensity_hist": np.histogram(intensity, INTENSITY_BINS)[0] / max(len(r), 1),
        "range_median_m": float(np.median(r)),
        "range_p90_m": float(np.percentile(r, 90)),
        "intensity_mean": float(intensity.mean()),
        "intensity_zero_share": float(np.mean(intensity < 0.01)),
        "empty_cells": float(1.0 - grid.mean()),
    }


def kitti_scans(seq: str = "00") -> list[tuple[str, dict]]:
    """Stats of the real KITTI scans of a sequence folder."""
    out = []
    for f in sorted((KITTI / "sequences" / seq / "velodyne").glob("*.bin")):
        a = np.fromfile(f, dtype=np.float32).reshape(-1, 4)
        out.append(
            (
                f"kitti {seq}/{f.stem}",
                scan_stats(a[:, :3], a[:, 3], kitti_rings_from_order(a[:, :3])),
            )
        )
    return out


def sim_scans(world: str, n: int, seed: int) -> list[tuple[str, dict]]:
    """Stats of HDL-64E scans simulated along the start of KITTI 00's own trajectory."""
    traj = kitti_trajectory(KITTI / "poses" / "00.txt", max_scans=max(n + 20, 300))
    sensor = get_sensor("hdl64e")
    env = World(world, traj.path(1.0, sensor.mount_height_m), seed=seed)
    sim = LidarSimulator(sensor, env)
    rng = np.random.default_rng(seed)
    out = []
    for k in range(n):
        s = sim.scan(traj, 0.1 * k, k, rng)
        out.append((f"sim {world}/{k:06d}", scan_stats(s.xyz, s.intensity, s.ring.astype(int))))
    return out


def plot(rows: list[tuple[str, dict]], png: Path) -> None:
    """Four panels: points per ring, range histogram, intensity histogram, numbers."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(2, 2, figsize=(13, 8))
    for name, st in rows:
        style = "-" if name.startswith("kitti") else "--"
        ax[0, 0].plot(st["ring_counts"], style, label=name)
        ax[0, 1].plot(RANGE_BINS[:-1] + 1, st["range_hist"], style, label=name)
        ax[1, 0].plot(INTENSITY_BINS[:-1] + 0.01, st["intensity_hist"], style, label=name)
    ax[0, 0].set(title="points per ring (0 = lowest)", xlabel="ring")
    ax[0, 1].set(title="range histogram (share per 2 m)", xlabel="m", yscale="log")
    ax[1, 0].set(title="intensity histogram (share per 0.02)", xlabel="intensity")
    ax[0, 0].legend(fontsize=7)
    ax[1, 1].axis("off")
    ax[1, 1].text(0, 1, table(rows), family="monospace", fontsize=7, va="top")
    fig.tight_layout()
    fig.savefig(png, dpi=90)


def table(rows: list[tuple[str, dict]]) -> str:
    """A fixed-width table of the scalar statistics."""
    keys = ["points", "range_median_m", "range_p90_m", "intensity_mean", "intensity_zero_share",
            "empty_cells"]  # fmt: skip
    head = f"{'scan':<20}" + "".join(f"{k[:14]:>15}" for k in keys)
    lines = [head]
    for name, st in rows:
        lines.append(f"{name:<20}" + "".join(f"{st[k]:>15.3f}" if isinstance(st[k], float)
                                              else f"{st[k]:>15d}" for k in keys))  # fmt: skip
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--world", default="urban", help="urban | highway | country")
    ap.add_argument("--scans", type=int, default=2, help="simulated scans to compare")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--png", type=Path, default=Path("sim_vs_kitti.png"))
    args = ap.parse_args()
    rows = kitti_scans() + sim_scans(args.world, args.scans, args.seed)
    print(table(rows))
    plot(rows, args.png)
    print(f"wrote {args.png}")


if __name__ == "__main__":
    main()
