# SPDX-License-Identifier: MIT
"""Benchmark: simulated scans per second (distortion, noise and traffic on) on this machine."""

from __future__ import annotations

import argparse
import time

import numpy as np

from cnnslam.lidar.sensors import get_sensor
from cnnslam.simulation.lidar import LidarSimulator
from cnnslam.simulation.motion import car_trajectory
from cnnslam.simulation.world import WORLDS, Traffic, World


def bench(sensor: str, world: str, scans: int, seed: int) -> dict:
    """Seconds for the world setup and scans/s for `scans` sweeps along a seeded drive."""
    model = get_sensor(sensor)
    traj = car_trajectory(scans * model.period_s + 2.0, seed, model.mount_height_m)
    t0 = time.perf_counter()
    env = World(world, traj.path(1.0, model.mount_height_m), seed=seed)
    sim = LidarSimulator(model, env, Traffic(env, seed), distortion=True, noise=True)
    rng = np.random.default_rng(seed)
    sim.scan(traj, 1.0, 0, rng)  # builds the first tiles
    t1 = time.perf_counter()
    points = 0
    for k in range(scans):
        points += len(sim.scan(traj, 1.0 + k * model.period_s, k, rng))
    t2 = time.perf_counter()
    return {"sensor": sensor, "world": world, "setup_s": t1 - t0, "scans": scans,
            "scans_per_s": scans / (t2 - t1), "points_per_scan": points / scans}  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--sensor", default="hdl64e")
    ap.add_argument("--world", default="urban", choices=WORLDS)
    ap.add_argument("--scans", type=int, default=50, help="timed scans (after one warm-up scan)")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    r = bench(args.sensor, args.world, args.scans, args.seed)
    print(f"{r['sensor']} {r['world']}: {r['scans_per_s']:.1f} scans/s, "
          f"{r['points_per_scan']:.0f} points/scan, world setup {r['setup_s']:.2f} s")  # fmt: skip


if __name__ == "__main__":
    main()
