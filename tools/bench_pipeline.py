# SPDX-License-Identifier: MIT
"""End-to-end speed of `cnnslam map` on a log, per stage, against KISS-ICP on the same scans.

    .venv/bin/python tools/bench_pipeline.py data/sim/08.mcap
    .venv/bin/python tools/bench_pipeline.py ../shared/data/real_city_clip
    .venv/bin/python tools/bench_pipeline.py LONG.mcap --memory

Targets (issue 37): `cnnslam map` end to end >= 1.5x KISS-ICP's scans/s on the same log in the
same run, on 2 CPU cores. Both end to end is the fair ratio: KISS-ICP's set-up and cnnslam's
reader decoding the scans, as the mapper's wall clock has its model loading and reading; the
ratio to KISS-ICP timed inside the peer alone (log reading left out, as the benchmark does) is
printed too. `--memory` runs the mapper alone on a (long) log and reports the peak resident
memory (target <= 3 GB for 4541 scans), sampled along the run too, so a growing map or graph
shows up.
"""

from __future__ import annotations

import argparse
import os
import resource
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # as the cnnslam command does (cli.py)

from cnnslam.config import load_config  # noqa: E402
from cnnslam.pipeline import Mapper  # noqa: E402
from cnnslam.runtime import reuse_large_blocks  # noqa: E402

TARGET_SCANS_PER_S = 20.0
TARGET_RATIO = 1.5  # cnnslam map end to end over KISS-ICP's scans/s (issue 37)
NOT_PROCESSING = ("read", "load")  # I/O and one-off set-up inside the wall time
BESIDE = ("thin", "keep")  # stages of the reader and map-keeper threads, beside the odometry


def rss_mib() -> float:
    """Current resident set size (MiB), from /proc/self/status."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    return float("nan")


def peak_rss_mib() -> float:
    """Peak resident set size of this process so far (ru_maxrss is KiB on Linux)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def run_mapper(
    log: str | Path,
    out_dir: str | Path,
    max_scans: int | None = None,
    model: str | None = None,
    config: str | None = None,
    threads: int | None = None,
    progress=None,
    registration: bool | None = None,
):
    """Mapper(load_config(...), log, out).run(): the summary and the mapper (poses, stamps).

    threads: torch threads of the mapper (None: the config's, 1 by default); registration:
    odometry.registration (None: the config's)."""
    overrides = {"input": {"max_scans": max_scans}, "model": {}}
    if registration is not None:
        overrides["odometry"] = {"registration": registration}
    if threads is not None:
        overrides["model"]["threads"] = threads
    if model:
        overrides["model"]["checkpoint"] = str(model)
    mapper = Mapper(load_config(config, overrides), log, out_dir, progress=progress)
    t0 = time.perf_counter()
    summary = mapper.run()
    mapper.elapsed_s = time.perf_counter() - t0  # summary.wall_s leaves the writing out
    return summary, mapper


def stage_table(summary) -> str:
    """Seconds, ms per scan and share of the wall time of every stage."""
    n = max(summary.scans, 1)
    lines = [f"{'stage':<10} {'s':>8} {'ms/scan':>9} {'share':>7}"]
    for stage, s in sorted(summary.stage_s.items(), key=lambda kv: -kv[1]):
        share = 100.0 * s / max(summary.wall_s, 1e-9)
        where = "   (a thread beside the odometry)" if stage in BESIDE else ""
        lines.append(f"{stage:<10} {s:>8.2f} {1e3 * s / n:>9.1f} {share:>6.1f}%{where}")
    other = summary.wall_s - sum(v for k, v in summary.stage_s.items() if k not in BESIDE)
    lines.append(f"{'(other)':<10} {other:>8.2f} {1e3 * other / n:>9.1f}")
    lines.append(f"{'wall':<10} {summary.wall_s:>8.2f} {1e3 * summary.wall_s / n:>9.1f}")
    return "\n".join(lines)


def processing_scans_per_s(summary) -> float:
    """Scans per second without waiting for the reader and loading the models."""
    busy = summary.wall_s - sum(summary.stage_s.get(k, 0.0) for k in NOT_PROCESSING)
    return summary.scans / max(busy, 1e-9)


def bench_speed(args) -> None:
    from cnnslam.evaluation.peers import run_kiss_icp

    with tempfile.TemporaryDirectory(prefix="cnnslam-bench-") as out:
        summary, mapper = run_mapper(
            args.log,
            out,
            args.max_scans,
            args.model,
            args.config,
            args.torch_threads,
            registration=args.registration,
        )
    e2e = summary.scans / mapper.elapsed_s
    proc = processing_scans_per_s(summary)
    print(f"cnnslam map {args.log}: {summary.scans} scans in {mapper.elapsed_s:.2f} s")
    print(
        f"  end to end      {e2e:7.1f} scans/s   (target >= {TARGET_SCANS_PER_S:g}; "
        f"results writing included)"
    )
    print(f"  summary.json    {summary.scans_per_s:7.1f} scans/s   (results writing included)")
    print(f"  without I/O     {proc:7.1f} scans/s   (read and load stages left out)")
    print(stage_table(summary))
    if args.no_peer:
        return
    t0 = time.perf_counter()
    kiss = run_kiss_icp(args.log, max_scans=summary.scans, threads=args.threads)
    kiss_e2e = kiss.scans / (time.perf_counter() - t0)
    print(
        f"KISS-ICP on the same {kiss.scans} scans: {kiss.scans_per_s:.1f} scans/s inside the "
        f"peer ({kiss.seconds:.2f} s, log reading left out), {kiss_e2e:.1f} scans/s end to end "
        "(the log read and decoded by cnnslam's reader)"
    )
    ratio = e2e / kiss_e2e
    print(
        f"ratio cnnslam / KISS-ICP: {ratio:.2f} end to end over end to end "
        f"(target >= {TARGET_RATIO:g}: {'met' if ratio >= TARGET_RATIO else 'not met'}), "
        f"{e2e / kiss.scans_per_s:.2f} end to end over KISS-ICP inside, "
        f"{proc / kiss.scans_per_s:.2f} without I/O over KISS-ICP inside"
    )


def bench_memory(args) -> None:
    samples: list[tuple[int, float]] = []
    every = max(args.sample_every, 1)

    def progress(i: int, total) -> None:
        if i % every == 0:
            samples.append((i, rss_mib()))

    base = rss_mib()
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="cnnslam-mem-") as out:
        summary, _ = run_mapper(
            args.log,
            out,
            args.max_scans,
            args.model,
            args.config,
            args.torch_threads,
            progress,
            registration=args.registration,
        )
    wall = time.perf_counter() - t0
    for i, mib in samples:
        print(f"  after scan {i:>6}: RSS {mib:7.0f} MiB")
    print(
        f"cnnslam map {args.log}: {summary.scans} scans, {summary.distance_m:.0f} m, "
        f"{wall:.1f} s ({summary.scans / wall:.1f} scans/s), map {summary.map_points} points"
    )
    opt = summary.stage_s.get("optimize", float("nan"))
    print(f"batch optimisation of {summary.scans} poses: {opt:.2f} s (target < 2 s)")
    child = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0
    print(
        f"RSS before the run {base:.0f} MiB; peak (ru_maxrss) {peak_rss_mib():.0f} MiB "
        f"(target < 3072 MiB), its registration process {child:.0f} MiB"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("log", nargs="?", default="data/sim/08.mcap")
    ap.add_argument("--max-scans", type=int, default=None)
    ap.add_argument("--model", help="translation checkpoint (default: the shipped one)")
    ap.add_argument("--config", help="cnnslam config YAML")
    ap.add_argument("--threads", type=int, default=2, help="KISS-ICP threads (all cores)")
    ap.add_argument(
        "--torch-threads", type=int, default=None, help="mapper's torch threads (default: config)"
    )
    ap.add_argument("--no-peer", action="store_true", help="skip KISS-ICP")
    ap.add_argument(
        "--registration",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="odometry.registration (default: the config's, on)",
    )
    ap.add_argument("--memory", action="store_true", help="peak RSS of the mapper alone")
    ap.add_argument("--sample-every", type=int, default=50, help="--memory: RSS every k scans")
    args = ap.parse_args()
    reuse_large_blocks()  # the allocator policy of the cnnslam command (cli.main)
    if args.memory:
        bench_memory(args)
    else:
        bench_speed(args)


if __name__ == "__main__":
    main()
