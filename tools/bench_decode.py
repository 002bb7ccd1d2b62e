# SPDX-License-Identifier: MIT
"""Throughput of MCAP read + PointCloud2 decode on simulated 120k-point scans."""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from cnnslam.io.mcap import McapReader, McapWriter
from cnnslam.io.pointcloud2 import decode_pointcloud2, encode_pointcloud2
from cnnslam.types import Scan


def simulated_scans(n: int, points: int, seed: int = 0) -> list[Scan]:
    """Scans shaped like a 64-beam sweep: x y z intensity ring time."""
    rng = np.random.default_rng(seed)
    az = np.linspace(-np.pi, np.pi, points // 64, endpoint=False)
    scans = []
    for k in range(n):
        ring = np.repeat(np.arange(64, dtype=np.int16), len(az))
        r = rng.uniform(2.0, 80.0, len(ring))
        el = np.radians(-24.8 + 26.8 * ring / 63.0)
        a = np.tile(az, 64)
        xyz = np.stack([r * np.cos(el) * np.cos(a), r * np.cos(el) * np.sin(a), r * np.sin(el)], 1)
        scans.append(
            Scan(
                stamp_ns=1_700_000_000_000_000_000 + k * 100_000_000,
                xyz=xyz.astype(np.float32),
                intensity=rng.random(len(ring)).astype(np.float32),
                ring=ring,
                point_time=((a + np.pi) / (2 * np.pi) * 0.1).astype(np.float32),
            )
        )
    return scans


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--scans", type=int, default=50, help="scans in the log (default 50)")
    ap.add_argument("--points", type=int, default=120_000, help="points per scan")
    ap.add_argument("--compression", default="zstd", choices=["zstd", "lz4", "none"])
    ap.add_argument("--repeat", type=int, default=3, help="best of N timed passes")
    args = ap.parse_args()

    scans = simulated_scans(args.scans, args.points)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bench.mcap"
        t = time.perf_counter()
        with McapWriter(path, compression=args.compression) as w:
            for s in scans:
                w.write_scan(s)
        write_s = time.perf_counter() - t
        payload_mb = sum(len(encode_pointcloud2(s)["data"]) for s in scans[:1]) * len(scans) / 1e6
        file_mb = path.stat().st_size / 1e6

        read_s = float("inf")
        for _ in range(args.repeat):
            t = time.perf_counter()
            n = sum(1 for _ in McapReader(path))
            read_s = min(read_s, time.perf_counter() - t)
        assert n == len(scans)

        msgs = [encode_pointcloud2(s) for s in scans[:10]]
        decode_s = float("inf")
        for _ in range(args.repeat):
            t = time.perf_counter()
            for m in msgs:
                decode_pointcloud2(m)
            decode_s = min(decode_s, (time.perf_counter() - t) / len(msgs))

    per_scan_mb = payload_mb / len(scans)
    print(
        f"{len(scans)} scans x {args.points} points, {per_scan_mb:.2f} MB of points a scan, "
        f"file {file_mb:.1f} MB ({args.compression})"
    )
    print(f"{'stage':<26}{'scans/s':>10}{'MB/s':>10}{'ms/scan':>10}")
    for name, seconds in (
        ("write (encode + mcap)", write_s / len(scans)),
        ("read + decode (McapReader)", read_s / len(scans)),
        ("decode only", decode_s),
    ):
        print(f"{name:<26}{1 / seconds:>10.1f}{per_scan_mb / seconds:>10.1f}{seconds * 1e3:>10.2f}")


if __name__ == "__main__":
    main()
