# SPDX-License-Identifier: MIT
"""Benchmark: batch LM and iSAM2 on a simulated pose chain, and VoxelMap peak memory."""

from __future__ import annotations

import argparse
import resource
import time

import numpy as np

from cnnslam.geometry import make_pose, relative, so3_exp
from cnnslam.graph import PoseGraph
from cnnslam.mapping import VoxelMap

STEP_M = np.array([1.0, 0.0, 0.0])  # 10 m/s at 10 Hz
SIGMA_T_M, SIGMA_R_RAD, SIGMA_G_RAD = 0.02, 1e-3, 0.02
GRAVITY_EVERY = 10


def _chain(n: int, rng: np.random.Generator) -> list[np.ndarray]:
    Ts = [np.eye(4)]
    for _ in range(1, n):
        Ts.append(
            Ts[-1] @ make_pose(so3_exp(rng.normal(0, 0.01, 3)), STEP_M + rng.normal(0, 0.1, 3))
        )
    return Ts


def bench_graph(n: int, mode: str, seed: int = 0) -> dict:
    """Build and solve the chain; returns timings in seconds."""
    rng = np.random.default_rng(seed)
    Ts = _chain(n, rng)
    g = PoseGraph(mode=mode)
    guess = np.eye(4)
    updates = []
    start = time.perf_counter()
    for i, T in enumerate(Ts):
        if i:
            rel = relative(Ts[i - 1], T)
            t_meas = rel[:3, 3] + rng.normal(0, SIGMA_T_M, 3)
            R_meas = rel[:3, :3] @ so3_exp(rng.normal(0, SIGMA_R_RAD, 3))
            guess = guess @ make_pose(R_meas, t_meas)  # dead reckoning, as the pipeline does
            g.add_pose(i, guess)
            g.add_translation(i - 1, i, t_meas, np.eye(3) * SIGMA_T_M**2)
            g.add_rotation(i - 1, i, R_meas, np.eye(3) * SIGMA_R_RAD**2)
        else:
            g.add_pose(0, guess)
        if i % GRAVITY_EVERY == 0:
            g.add_gravity(i, T[:3, :3].T @ np.array([0.0, 0.0, -1.0]), SIGMA_G_RAD)
        if mode == "incremental":
            t0 = time.perf_counter()
            g.update()
            updates.append(time.perf_counter() - t0)
    build_s = time.perf_counter() - start
    info = g.optimize()
    out = {"mode": mode, "poses": n, "build_s": build_s, "optimize_s": info["time_s"],
           "iterations": info["iterations"], "final_error": info["final_error"]}  # fmt: skip
    if updates:
        u = np.array(updates) * 1e3
        out |= {"isam2_update_ms_mean": u.mean(), "isam2_update_ms_p99": np.percentile(u, 99),
                "isam2_update_ms_max": u.max()}  # fmt: skip
    return out


def bench_map(scans: int, points: int = 120_000, seed: int = 0) -> dict:
    """Feed synthetic HDL-64E-sized scans along a straight drive; report time and peak RSS."""
    rng = np.random.default_rng(seed)
    m = VoxelMap()
    start = time.perf_counter()
    for k in range(scans):
        r = rng.uniform(2.0, 80.0, points)
        az = rng.uniform(-np.pi, np.pi, points)
        el = rng.uniform(-0.43, 0.04, points)  # HDL-64E vertical field of view, rad
        xyz = np.stack([r * np.cos(el) * np.cos(az), r * np.cos(el) * np.sin(az),
                        r * np.sin(el)], axis=1).astype(np.float32)  # fmt: skip
        m.add_scan(
            xyz,
            rng.uniform(0, 1, points).astype(np.float32),
            make_pose(t=np.array([1.0 * k, 0.0, 0.0])),
        )
    n = len(m)
    return {"scans": scans, "map_points": n, "time_s": time.perf_counter() - start,
            "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--poses", type=int, default=4541)
    parser.add_argument("--scans", type=int, default=200)
    parser.add_argument("--skip-incremental", action="store_true")
    args = parser.parse_args()
    results = [bench_graph(args.poses, "batch")]
    if not args.skip_incremental:
        results.append(bench_graph(args.poses, "incremental"))
    if args.scans:
        results.append(bench_map(args.scans))
    for r in results:
        print({k: round(float(v), 4) if isinstance(v, float) else v for k, v in r.items()})


if __name__ == "__main__":
    main()
