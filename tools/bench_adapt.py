# SPDX-License-Identifier: MIT
"""`cnnslam adapt` under a sensor shift the shipped CNN-t never saw: time, memory and the gain.

    .venv/bin/python tools/bench_adapt.py --build /tmp/shift
    .venv/bin/python tools/bench_adapt.py --train A.mcap B.mcap C.mcap --test D.mcap E.mcap

--build simulates the default shift into a folder (OS1-64 in the country world mounted 2.4 m
above the road, 60 s drives, seeds 21-23 to adapt on and 24-25 to test) and uses it. The
adaptation runs in this process (wall time, peak resident memory); each test log is then
mapped CNN-only (`odometry.registration: false`, no loops) with the shipped CNN-t and with the
adapted one, and scored with the KITTI metric against its ground truth.

Targets (issue 39): on the test logs t_err at least halved and <= 3 %; a 1000-scan log adapted
in <= 20 minutes on 2 cores with peak memory <= 4 GB.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # as the cnnslam command does (cli.py)

from cnnslam.config import load_config  # noqa: E402
from cnnslam.pipeline import Mapper  # noqa: E402
from cnnslam.training.adapt import adapt  # noqa: E402

SHIFT = {"world": "country", "sensor": "os1-64", "mount_height_m": 2.4, "seconds": 60.0}
TRAIN_SEEDS, TEST_SEEDS = (21, 22, 23), (24, 25)


def build(folder: Path) -> tuple[list[Path], list[Path]]:
    """The default shifted logs in folder (kept when already there)."""
    from cnnslam.simulation import simulate_log

    folder.mkdir(parents=True, exist_ok=True)
    out = []
    for seeds in (TRAIN_SEEDS, TEST_SEEDS):
        paths = []
        for s in seeds:
            p = folder / f"os{s}.mcap"
            if not p.with_name(p.stem + ".gt_kitti.txt").is_file():
                simulate_log(p, seed=s, **SHIFT)
            paths.append(p)
        out.append(paths)
    return out[0], out[1]


def cnn_only(log: Path, model: Path | None, out: Path) -> dict:
    """KITTI figures of a CNN-only map of a log (its ground truth inside the log)."""
    overrides = {"odometry": {"registration": False}, "loops": {"enabled": False}}
    overrides["output"] = {"write_map": False, "write_picture": False}
    if model is not None:
        overrides["model"] = {"checkpoint": str(model)}
    summary = Mapper(load_config(None, overrides), log, out).run()
    return summary.evaluation or {}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--build", type=Path, help="simulate the default shift into this folder")
    ap.add_argument("--train", type=Path, nargs="*", default=[], help="logs to adapt on")
    ap.add_argument("--test", type=Path, nargs="*", default=[], help="logs to test CNN-only on")
    ap.add_argument("--minutes", type=float, default=10.0, help="adapt's training budget")
    ap.add_argument(
        "--refiner", action=argparse.BooleanOptionalAction, default=None,
        help="also adapt the refining CNN-t (default: as adapt does)",
    )  # fmt: skip
    ap.add_argument("--work", type=Path, help="folder for the model and its work files")
    ap.add_argument("--json", type=Path, help="write the figures here")
    args = ap.parse_args()
    train, test = build(args.build) if args.build else ([], [])
    train, test = args.train or train, args.test or test
    if not train:
        ap.error("give --train logs, or --build FOLDER")
    work = args.work or Path(tempfile.mkdtemp(prefix="bench_adapt_"))
    model = work / "adapted.pt"
    t0 = time.perf_counter()
    kw = {} if args.refiner is None else {"refiner": args.refiner}
    result = adapt(train, model, minutes=args.minutes, **kw)
    wall = time.perf_counter() - t0
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    frames = sum(x["frames"] for x in result.logs)
    print(result.format())
    print(f"adapt: {frames} scans in {wall / 60:.1f} min, peak memory {peak:.0f} MiB")
    rows = []
    for log in test:
        before = cnn_only(log, None, work / f"{log.stem}_shipped")
        after = cnn_only(log, model, work / f"{log.stem}_adapted")
        rows.append({"log": log.name, "shipped": before, "adapted": after})
        print(
            f"{log.name}: CNN-only t_err {before.get('t_err_pct', float('nan')):.2f} % shipped, "
            f"{after.get('t_err_pct', float('nan')):.2f} % adapted; ATE "
            f"{before.get('ate_rmse_m', float('nan')):.2f} -> "
            f"{after.get('ate_rmse_m', float('nan')):.2f} m"
        )
    if args.json:
        args.json.write_text(
            json.dumps(
                {
                    "adapt_min": wall / 60,
                    "peak_mib": peak,
                    "frames": frames,
                    "tests": rows,
                    "held_out": result.held_out,
                },
                indent=1,
            )  # fmt: skip
        )


if __name__ == "__main__":
    main()
