# SPDX-License-Identifier: MIT
"""The benchmark report: the paper's Tables I-III beside ours, peers on the same logs, one run.

    .venv/bin/python tools/benchmark.py            # full: every scan of the test sequences
    .venv/bin/python tools/benchmark.py --quick    # a few minutes: the first scans of each
    .venv/bin/python tools/benchmark.py --rewrite-report   # REPORT.md again from report.json

Writes benchmarks/REPORT.md, benchmarks/report.json (every figure) and benchmarks/*.png
(trajectories, top view in the LiDAR frame). The paper's figures are on real KITTI; ours are on
the simulated suite (data/sim), so they sit side by side, never in one column.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import logging
import os
import platform
import shlex
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # as the cnnslam command does (cli.py)

import numpy as np  # noqa: E402

from cnnslam.evaluation import ate, kitti_odometry_error, kitti_pooled  # noqa: E402
from cnnslam.evaluation.peers import (  # noqa: E402
    PEERS,
    compose,
    log_ground_truth,
    path_length_m,
)
from cnnslam.geometry import matrix_to_rpy, rotation_angle, step_motions  # noqa: E402
from cnnslam.io.atomic import atomic_write  # noqa: E402
from cnnslam.io.trajectory import write_kitti_poses  # noqa: E402
from cnnslam.nn.classification import AXIS_NAMES  # noqa: E402

log = logging.getLogger("benchmark")

ROOT = Path(__file__).resolve().parent.parent
TEST_SEQUENCES = ("08", "09", "10")
# The classifiers of Table II and row (f), one per axis (benchmarks/models/README.md), kept with
# the report.
SHIPPED_CLASSIFIERS = [
    ROOT / "benchmarks" / "models" / f"{name}_classifier.pt" for name in AXIS_NAMES.values()
]
TABLE1_N = (1, 2, 3, 5, 7)
QUICK_SCANS = 150  # the KITTI metric needs >= 100 m of path; 60 scans of 08 are ~21 m
THREADS = 2

# The paper's figures (Velas et al. 2018, real KITTI), from the `tabular` blocks of its LaTeX
# source (../shared/paper/): its errors are fractions there (0.0102), percentages here (1.02).
# They live here, not in report.json, so a report rewritten from an older report.json has them.
PAPER_TABLE1 = {  # N: KITTI error % of CNN-t, CNN-R, CNN-Rt; forward s/frame on GPU and CPU
    1: {"cnn_t_pct": 1.84, "cnn_r_pct": 37.94, "cnn_rt_pct": 38.27, "gpu_ms": 4, "cpu_ms": 65},
    2: {"cnn_t_pct": 1.29, "cnn_r_pct": 27.52, "cnn_rt_pct": 27.64, "gpu_ms": 13, "cpu_ms": 194},
    3: {"cnn_t_pct": 1.11, "cnn_r_pct": 26.15, "cnn_rt_pct": 26.17, "gpu_ms": 26, "cpu_ms": 393},
    5: {"cnn_t_pct": 1.03, "cnn_r_pct": 26.46, "cnn_rt_pct": 26.56, "gpu_ms": 67, "cpu_ms": 987},
    7: {"cnn_t_pct": 1.30, "cnn_r_pct": 25.34, "cnn_rt_pct": 25.46, "gpu_ms": 125, "cpu_ms": 1873},
}
PAPER_TABLE2_ERR_PCT = {  # window W of the rotation classifier: KITTI odometry error %
    "1": 3.573, "3": 3.433, "5": 3.504, "7": 3.629, "9": 3.704, "11": 3.712, "13": 3.719,
    "all": 3.719,
}  # fmt: skip
# Table III, KITTI error % per test sequence and the test average; "t": translation only (the
# rotation from ground truth), "6dof": rotation and translation estimated.
PAPER_TABLE3_COLUMNS = {
    "loam_full_t": "LOAM-full, translation only",
    "loam_online_t": "LOAM-online, translation only",
    "cnn_regression_t": "CNN-regression, translation only",
    "loam_full_6dof": "LOAM-full, rotation and translation",
    "loam_online_6dof": "LOAM-online, rotation and translation",
    "cnn_regression_6dof": "CNN-regression, rotation and translation",
    "cnn_classification_6dof": "CNN-classification, rotation and translation",
}
PAPER_TABLE3 = {
    "08": (1.07, 1.45, 0.96, 2.39, 3.49, 27.16, 2.89),
    "09": (3.68, 3.80, 0.98, 3.22, 4.30, 23.73, 4.94),
    "10": (2.13, 1.96, 1.28, 2.95, 3.99, 28.23, 3.27),
    "test average": (1.86, 2.08, 1.02, 2.68, 3.76, 26.55, 3.43),
}
# Our Table III rows that repeat one of the paper's columns.
PAPER_COLUMN_OF_ROW = {
    "a": "cnn_regression_t",
    "c": "cnn_regression_6dof",
    "f": "cnn_classification_6dof",
}
# The paper's LOAM columns, shown as rows of their own below ours.
PAPER_ONLY_ROWS = ("loam_full_t", "loam_online_t", "loam_full_6dof", "loam_online_6dof")
NOT_TRAINED = "not trained in this budget"

ROWS = {
    "a": "CNN-t + ground-truth rotation (paper's CNN-t protocol)",
    "b": "cnnslam map: CNN-t + IMU rotation, GTSAM graph",
    "c": "CNN-R rotation + CNN-t translation (no IMU)",
    "d": "KISS-ICP",
    "e": "small_gicp frame-to-frame GICP",
    "f": "classifier rotation (W = 3) + CNN-t translation (no IMU)",
}


def paper_figures() -> dict:
    """The paper's Tables I-III (real KITTI, errors in %), for report.json."""
    return {
        "source": "Velas et al. 2018, Tables I-III (real KITTI); errors in %",
        "table1": {str(n): row for n, row in PAPER_TABLE1.items()},
        "table2_odometry_err_pct": dict(PAPER_TABLE2_ERR_PCT),
        "table3_err_pct": {
            seq: dict(zip(PAPER_TABLE3_COLUMNS, row, strict=True))
            for seq, row in PAPER_TABLE3.items()
        },
    }


def row_f_method(classifier_axes) -> str:
    """Row (f) names which axes the classifiers give and which CNN-R fills in."""
    names = [AXIS_NAMES[a] for a in "xyz" if a in classifier_axes]
    rest = [AXIS_NAMES[a] for a in "xyz" if a not in classifier_axes]
    cnn_r = f" + CNN-R {', '.join(rest)}" if rest else ""
    return f"classifier {', '.join(names)} (W = 3){cnn_r} + CNN-t translation (no IMU)"


@dataclass
class Run:
    """One method on one sequence."""

    poses: np.ndarray
    seconds: float  # what the scans/s column divides by
    timing: str  # what the seconds cover


# Sequences and ground truth ------------------------------------------------------------------


def ground_truth(log: Path, n: int | None) -> np.ndarray:
    """LiDAR-frame ground truth of a simulated log (one pose per scan, first = identity)."""
    return log_ground_truth(log, n)


def score(gt: np.ndarray, est: np.ndarray) -> dict:
    """KITTI (LiDAR frame, no Tr: the simulated ground truth is the LiDAR's) and SE(3) ATE."""
    if len(gt) != len(est):
        raise ValueError(f"{len(est)} estimated poses for {len(gt)} ground-truth poses")
    k = kitti_odometry_error(gt, est)
    a = ate(gt, est, align="se3")
    return {
        "kitti": k,
        "t_err_pct": _finite(k.t_err_pct),
        "r_err_deg_100m": _finite(k.r_err_deg_100m),
        "segments": k.num_segments,
        "ate_rmse_m": float(a.stats.rmse),
        "poses": len(gt),
    }


def _finite(x: float) -> float | None:
    return float(x) if np.isfinite(x) else None


# Methods -------------------------------------------------------------------------------------


def encoded(log: Path, model, cache_dir: Path, n: int | None):
    """Cached encoded frames of a log with the model's encoder settings (encoded once if not)."""
    from cnnslam.training.datasets import encode_log

    seq = encode_log(log, model.encoder(), cache_dir)
    return seq.images if n is None else seq.images[:n]


def stream(model, images) -> tuple[list, float]:
    """The model's estimates for frames 1..K-1 through `push`, and the seconds it took."""
    model.reset()
    out, seconds = [], 0.0
    for img in images:
        frame = np.asarray(img, dtype=np.float32)
        t0 = time.perf_counter()
        pred = model.push(frame)
        seconds += time.perf_counter() - t0
        if pred is not None:
            out.append(pred[0])
    return out, seconds


def run_cnn_t_gt_rotation(log: Path, model, gt: np.ndarray, cache_dir: Path) -> Run:
    """(a) the paper's CNN-t protocol: T_n = T_{n-1} [R_gt | t_cnn]."""
    images = encoded(log, model, cache_dir, len(gt))
    t, seconds = stream(model, images)
    R_gt = [(np.linalg.inv(gt[i - 1]) @ gt[i])[:3, :3] for i in range(1, len(gt))]
    return Run(compose(t, R_gt), seconds, "CNN forward on cached encodings")


def cnn_streams(log: Path, t_model, r_model, n: int, cache_dir: Path) -> tuple[list, list, float]:
    """CNN-t translations and CNN-R rotations of every frame, and the seconds of both forwards."""
    t_img = encoded(log, t_model, cache_dir, n)
    r_img = t_img if r_model.settings == t_model.settings else encoded(log, r_model, cache_dir, n)
    t, t_s = stream(t_model, t_img)
    R, r_s = stream(r_model, r_img)
    return t, R, t_s + r_s


def run_cnn_r_t(streams: tuple[list, list, float]) -> Run:
    """(c) rotation from CNN-R, translation from CNN-t, no IMU."""
    t, R, seconds = streams
    return Run(compose(t, R), seconds, "both CNN forwards on cached encodings")


def run_classifier_r_t(streams: tuple[list, list, float], classified) -> Run:
    """(f) the axes with a classifier (W = 3) from it, the others from CNN-R, translation from
    CNN-t."""
    t, R_cnn, seconds = streams
    model, probs, cls_s = classified
    R = []
    for p, rc in zip(probs, R_cnn, strict=True):
        R.append(model.estimate_with(p, rc, np.eye(3), 3)[0])
    return Run(compose(t, R), seconds + cls_s, "all networks, classifiers on raw scans")


def frame_rotation_errors(rel: np.ndarray, R: list) -> tuple[np.ndarray, np.ndarray]:
    """Per-frame errors (deg) of estimated rotations R against true motions rel (F, 4, 4):
    the whole angle (F,), and roll, pitch and yaw apart (F, 3)."""
    angle = [np.degrees(rotation_angle(m[:3, :3].T @ r)) for m, r in zip(rel, R, strict=True)]
    rpy = [
        np.degrees(np.abs(np.subtract(matrix_to_rpy(r), matrix_to_rpy(m[:3, :3]))))
        for m, r in zip(rel, R, strict=True)
    ]
    return np.array(angle), np.array(rpy).reshape(-1, 3)


def cnn_r_gt_translation(log: Path, r_model, gt: np.ndarray, cache_dir: Path):
    """CNN-R's protocol: T_n = T_{n-1} [R_cnn | t_gt]; the KITTI errors, the per-frame angle
    errors and the roll, pitch and yaw errors (deg)."""
    R, _ = stream(r_model, encoded(log, r_model, cache_dir, len(gt)))
    rel = step_motions(gt)[1:]
    angle, rpy = frame_rotation_errors(rel, R)
    return kitti_odometry_error(gt, compose(rel[:, :3, 3], R)), angle, rpy


def require_n(flag: str, N: int, path: str, model) -> None:
    """A Table I checkpoint given for N must have N previous frames."""
    if model.n_previous != N:
        raise SystemExit(f"{flag} {N}={path}: the network has N={model.n_previous}")


def score_rotation_checkpoint(
    path: str, N: int, logs: dict, gts: dict, cache_dir: Path, mirror: bool
) -> dict:
    """Table I, CNN-R or CNN-Rt column: the rotations with ground-truth translations (pooled
    KITTI r_err and the mean angle error a frame)."""
    from cnnslam.nn.models import RotationModel

    r_model = RotationModel.load(path, threads=THREADS, mirror=mirror)
    require_n(f"--checkpoints-{r_model.net.config.kind.lower()}", N, path, r_model)
    runs = [cnn_r_gt_translation(logs[s], r_model, gts[s], cache_dir) for s in logs]
    pooled = kitti_pooled([k for k, _, _ in runs])
    return {
        "checkpoint": str(path),
        # KITTI t_err of the rotations with true translations: what the paper's CNN-R reports
        "rotation_t_err_pct": _finite(pooled.t_err_pct),
        "r_err_deg_100m": _finite(pooled.r_err_deg_100m),
        "frame_angle_err_deg": float(np.mean(np.concatenate([a for _, a, _ in runs]))),
    }


def run_mapper(
    log: Path, model: str, rotation_model: str | None, n: int | None, mirror: bool
) -> Run:
    """(b) the `cnnslam map` pipeline, end to end (reading, encoding, graph, map, writing)."""
    from cnnslam.config import load_config
    from cnnslam.pipeline import Mapper

    overrides = {
        "input": {"max_scans": n},
        # torch threads: the config's default (1), the fastest end to end (tools/bench_pipeline.py)
        "model": {
            "checkpoint": model,
            "rotation_checkpoint": rotation_model,
            "mirror_average": mirror,
        },
    }
    with tempfile.TemporaryDirectory(prefix="cnnslam-bench-") as out:
        mapper = Mapper(load_config(None, overrides), log, out)
        t0 = time.perf_counter()
        summary = mapper.run()
        seconds = time.perf_counter() - t0
    run = Run(mapper.poses, seconds, "end to end, log reading and map included")
    run.summary = summary.__dict__  # type: ignore[attr-defined]
    return run


def run_peer(name: str, log: Path, n: int | None) -> Run:
    r = PEERS[name](log, max_scans=n, threads=THREADS)
    return Run(r.poses, r.seconds, "inside the peer, log reading left out")


# Table I -------------------------------------------------------------------------------------


def forward_times(repeats: int, rings: int, arch: dict) -> dict[int, dict]:
    """Naive and streaming forward ms per frame of CNN-t for each N (tools/bench_forward.py),
    with the architecture `arch` (the evaluated CNN-t's) at every N."""
    import torch
    from bench_forward import bench_model

    torch.set_num_threads(THREADS)
    out = {}
    for n in TABLE1_N:
        naive, streaming = bench_model(n, rings, repeats, arch)
        out[n] = {"naive_ms": naive, "streaming_ms": streaming}
        log.info("Table I: N=%d naive %.1f ms, streaming %.1f ms", n, naive, streaming)
    return out


def checkpoint_budget(path: str | Path) -> dict:
    """What a checkpoint says about its training: epochs, steps, seconds, data."""
    from cnnslam.nn.checkpoint import load_checkpoint

    ckpt = load_checkpoint(path)
    meta, cfg = ckpt.meta, ckpt.meta.get("train_config", {})
    optim, data = cfg.get("optim", {}), cfg.get("data", {})
    history = meta.get("history", [])
    return {
        "path": str(path),
        "kind": ckpt.net_config.get("kind"),
        "n_previous": ckpt.net_config.get("n_previous"),
        "epoch": meta.get("epoch"),
        "epochs_planned": optim.get("epochs"),
        "batch_size": optim.get("batch_size"),
        "max_steps_per_epoch": optim.get("max_steps_per_epoch"),
        "train_seconds": round(sum(h.get("seconds", 0.0) for h in history), 1) or None,
        "device": cfg.get("device"),
        "threads": cfg.get("threads"),
        "train_logs": data.get("train"),
        "best_score": meta.get("best_score"),
        "encoder": ckpt.encoder,
        "init_cnn_from": cfg.get("init_cnn_from"),
        "init_from": cfg.get("init_from"),
    }


def budget_line(b: dict) -> str:
    if b.get("epoch") is None:
        return f"`{b['path']}`: CNN-{b['kind']} N={b['n_previous']}; no training metadata"
    steps = b.get("max_steps_per_epoch")
    parts = [
        f"CNN-{b['kind']} N={b['n_previous']}",
        f"epoch {b['epoch']} of {b['epochs_planned']}",
        f"batch {b['batch_size']}" + (f", <= {steps} steps/epoch" if steps else ""),
        f"{b['train_seconds']} s of training" if b.get("train_seconds") else "time not recorded",
        f"on {b.get('device')} x {b.get('threads')} threads",
        f"train data {', '.join(f'`{x}`' for x in b.get('train_logs') or []) or '?'}",
    ]
    if b.get("init_cnn_from"):
        parts.append(f"CNN part initialised from `{b['init_cnn_from']}`")
    if b.get("init_from"):
        parts.append(
            f"every weight initialised from `{b['init_from']}` (earlier training not counted)"
        )
    return f"`{b['path']}`: " + "; ".join(parts)


# The run -------------------------------------------------------------------------------------


def machine() -> dict:
    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    versions = {}
    for mod in ("cnnslam", "torch", "numpy", "gtsam", "kiss_icp", "small_gicp"):
        try:
            from importlib.metadata import version

            versions[mod] = version(mod.replace("_", "-"))
        except Exception:
            versions[mod] = "?"
    return {
        "nproc": os.cpu_count(),
        "usable_cores": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None,
        "cpu_model": cpu,
        "python": platform.python_version(),
        "platform": platform.platform(),
        "versions": versions,
        "threads": THREADS,
        "load_average_at_start": list(os.getloadavg()) if hasattr(os, "getloadavg") else None,
    }


def run_benchmark(args) -> dict:
    """Every measurement of the report, in one process, as a JSON-ready dict (plus plots)."""
    from cnnslam.nn.models import RotationModel, TranslationModel

    t_start = time.perf_counter()
    n = args.max_scans
    out_dir = Path(args.out)
    logs = {s: Path(args.data) / f"{s}.mcap" for s in args.sequences}
    mirror = args.mirror
    t_model = TranslationModel.load(args.model, threads=THREADS, mirror=mirror)
    r_model = (
        RotationModel.load(args.rotation_model, threads=THREADS, mirror=mirror)
        if args.rotation_model
        else None
    )
    report: dict = {
        "date": dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds"),
        "command": " ".join(shlex.quote(a) for a in [sys.executable, *sys.argv]),
        "mode": "quick" if args.quick else ("full" if n is None else "partial"),
        "max_scans": n,
        "mirror_average": mirror,
        "machine": machine(),
        "models": {"translation": checkpoint_budget(args.model)},
        "sequences": {},
        "table1": {},
        "table2": None,
        "table3": {},
        "paper": paper_figures(),
    }
    if args.rotation_model:
        report["models"]["rotation"] = checkpoint_budget(args.rotation_model)

    # Table I: timing for every N; t_err only for N with a trained checkpoint.
    rings = t_model.net.config.n_rings
    times = forward_times(args.repeats, rings, t_model.net.config.to_dict())
    checkpoints = dict(args.checkpoints)
    checkpoints.setdefault(t_model.n_previous, args.model)
    gts = {s: ground_truth(p, n) for s, p in logs.items()}
    for s, gt in gts.items():
        report["sequences"][s] = {
            "log": str(logs[s]),
            "scans": len(gt),
            "length_m": path_length_m(gt),
        }
    cnn_t_runs: dict[tuple[str, str], Run] = {}

    def cnn_t_run(ckpt: str, model, s: str) -> Run:
        """Row (a) of one checkpoint on one sequence, computed once (Tables I and III share it)."""
        if (ckpt, s) not in cnn_t_runs:
            cache = Path(args.cache_dir)
            cnn_t_runs[ckpt, s] = run_cnn_t_gt_rotation(logs[s], model, gts[s], cache)
        return cnn_t_runs[ckpt, s]

    def cnn_t_pooled(ckpt: str, model):
        """Row (a) of one checkpoint, KITTI errors pooled over the test sequences."""
        return kitti_pooled(
            [kitti_odometry_error(gts[s], cnn_t_run(ckpt, model, s).poses) for s in logs]
        )

    for N in TABLE1_N:
        row = dict(times[N])
        if N in checkpoints:
            model = (
                t_model
                if checkpoints[N] == args.model
                else TranslationModel.load(checkpoints[N], threads=THREADS, mirror=mirror)
            )
            require_n("--checkpoints", N, checkpoints[N], model)
            pooled = cnn_t_pooled(checkpoints[N], model)
            row["t_err_pct"] = _finite(pooled.t_err_pct)
            row["r_err_deg_100m"] = _finite(pooled.r_err_deg_100m)
            row["checkpoint"] = str(checkpoints[N])
            if checkpoints[N] != args.model:
                report["models"][f"table1_N{N}"] = checkpoint_budget(checkpoints[N])
        else:
            row["t_err_pct"] = NOT_TRAINED
        for kind, ckpts in (("R", args.checkpoints_r), ("Rt", args.checkpoints_rt)):
            path = dict(ckpts).get(N)
            if path is not None:
                row[kind] = score_rotation_checkpoint(
                    path, N, logs, gts, Path(args.cache_dir), mirror
                )
                if kind == "Rt":  # its translations too, with ground-truth rotations
                    rt_model = TranslationModel.load(path, threads=THREADS, mirror=mirror)
                    row[kind]["t_err_pct"] = _finite(cnn_t_pooled(path, rt_model).t_err_pct)
                report["models"][f"table1_{kind}_N{N}"] = checkpoint_budget(path)
                log.info("Table I: CNN-%s N=%d %s", kind, N, row[kind])
        report["table1"][str(N)] = row

    # Table II: the classifier's window W, only with classifier checkpoints.
    classified: dict = {}
    if args.classifier:
        report["table2"], classified = table2(args, logs, gts)
        report["classifiers"] = list(args.classifier)

    # Table III: every method on every test sequence, then pooled.
    rows = dict(ROWS)
    if classified:
        rows["f"] = row_f_method(next(iter(classified.values()))[0].nets)
    runs: dict[str, dict[str, Run]] = {k: {} for k in rows}
    for s, log_path in logs.items():
        gt = gts[s]
        log.info("Table III: sequence %s (%d scans)", s, len(gt))
        runs["a"][s] = cnn_t_run(args.model, t_model, s)
        runs["b"][s] = run_mapper(log_path, args.model, args.rotation_model, n, mirror)
        streams = None
        if r_model is not None:
            streams = cnn_streams(log_path, t_model, r_model, len(gt), Path(args.cache_dir))
            runs["c"][s] = run_cnn_r_t(streams)
        if not args.no_peers:
            runs["d"][s] = run_peer("kiss-icp", log_path, n)
            runs["e"][s] = run_peer("small-gicp", log_path, n)
        if classified and streams is not None:
            runs["f"][s] = run_classifier_r_t(streams, classified[s])
    for key, per_seq in runs.items():
        if not per_seq:
            report["table3"][key] = {"method": rows[key], "available": False}
            continue
        entry = {
            "method": rows[key],
            "available": True,
            "timing": next(iter(per_seq.values())).timing,
            "per_sequence": {},
        }
        kitti = []
        sq_err, n_poses, seconds, scans = 0.0, 0, 0.0, 0
        for s, run in per_seq.items():
            sc = score(gts[s], run.poses)
            kitti.append(sc.pop("kitti"))
            sc["scans_per_s"] = len(run.poses) / max(run.seconds, 1e-9)
            sc["seconds"] = run.seconds
            entry["per_sequence"][s] = sc
            sq_err += sc["ate_rmse_m"] ** 2 * len(run.poses)
            n_poses += len(run.poses)
            seconds += run.seconds
            scans += len(run.poses)
            if getattr(run, "summary", None):
                entry["per_sequence"][s]["stage_s"] = run.summary["stage_s"]
            plot(out_dir / f"traj_{s}_{key}.png", gts[s], run.poses, f"{s}: ({key}) {rows[key]}")
            (out_dir / "poses").mkdir(parents=True, exist_ok=True)
            write_kitti_poses(out_dir / "poses" / f"{s}_{key}.txt", run.poses)
        pooled = kitti_pooled(kitti)
        entry["pooled"] = {
            "t_err_pct": _finite(pooled.t_err_pct),
            "r_err_deg_100m": _finite(pooled.r_err_deg_100m),
            "segments": pooled.num_segments,
            "ate_rmse_m": float(np.sqrt(sq_err / max(n_poses, 1))),
            "scans_per_s": scans / max(seconds, 1e-9),
        }
        report["table3"][key] = entry
    for s in logs:
        report["sequences"][s]["segments"] = report["table3"]["a"]["per_sequence"][s]["segments"]
    report["wall_s"] = round(time.perf_counter() - t_start, 1)
    return report


def table2(args, logs: dict[str, Path], gts: dict[str, np.ndarray]) -> tuple[dict, dict]:
    """Classifier rotations (Sec. III-C) for each window W, composed with ground-truth
    translations, scored with the KITTI rotation error and the mean per-frame angle error.
    Also returns, per sequence, the model, its per-frame probabilities and seconds (row f)."""
    from cnnslam.io.registry import open_log
    from cnnslam.nn.models import ClassifierRotationModel

    # The networks run once per frame; every window W reads the same probabilities.
    model = ClassifierRotationModel.load(args.classifier, threads=THREADS)
    probs: dict[str, list] = {}
    seconds: dict[str, float] = {}
    for s, log_path in logs.items():
        gt, prev, probs[s], seconds[s] = gts[s], None, [], 0.0
        for k, scan in enumerate(open_log(log_path)):
            if k >= len(gt):
                break
            t0 = time.perf_counter()
            if prev is not None:
                probs[s].append(model.axis_probabilities(prev, scan.xyz, scan.intensity, scan.ring))
            prev = model.encoder().encode(scan.xyz, scan.intensity, scan.ring)
            seconds[s] += time.perf_counter() - t0
        log.info("Table II: sequence %s classified (%d frames)", s, len(probs[s]))
    frames = sum(len(g) for g in gts.values())
    out = {}
    for W in args.windows:
        kitti, angle_err, rpy_err = [], [], []
        for s, gt in gts.items():
            rel = step_motions(gt)[1:]
            R = [model.estimate(p, W)[0] for p in probs[s]]
            angle, rpy = frame_rotation_errors(rel, R)
            angle_err.append(angle)
            rpy_err.append(rpy)
            kitti.append(kitti_odometry_error(gt, compose(rel[:, :3, 3], R)))
        pooled = kitti_pooled(kitti)
        angle_err, rpy_err = np.concatenate(angle_err), np.concatenate(rpy_err)
        out[str(W)] = {
            "r_err_deg_100m": _finite(pooled.r_err_deg_100m),
            "t_err_pct": _finite(pooled.t_err_pct),
            "mean_frame_angle_err_deg": float(angle_err.mean()) if angle_err.size else None,
            **{
                f"mean_frame_{name}_err_deg": float(rpy_err[:, j].mean()) if rpy_err.size else None
                for j, name in enumerate(AXIS_NAMES.values())
            },
            "ms_per_frame": 1e3 * sum(seconds.values()) / max(frames, 1),
        }
    return out, {s: (model, probs[s], seconds[s]) for s in logs}


def plot(path: Path, gt: np.ndarray, est: np.ndarray, title: str) -> None:
    from cnnslam.evaluation.plots import plot_trajectory

    plot_trajectory(path, gt, est, frame="lidar", title=title)


# The report ----------------------------------------------------------------------------------


def _f(x, spec: str = ".2f") -> str:
    if x is None:
        return "n/a"
    if isinstance(x, str):
        return x
    return format(x, spec) if np.isfinite(x) else "n/a"


def _paper(x, spec: str = ".2f") -> str:
    """A figure of the paper, or a dash where it has none."""
    return "—" if x is None else format(x, spec)


def _ours(entry: dict, key: str) -> str:
    """One of our figures in a Table I cell, or a dash where the network was not given."""
    return _f(entry.get(key), ".2f") if entry else "—"


def markdown(r: dict) -> str:
    m = r["machine"]
    seqs = r["sequences"]
    L = [
        "# cnnslam benchmark report",
        "",
        f"- Date: {r['date']} ({r['mode']} mode"
        + (
            f", first {r['max_scans']} scans of each sequence)"
            if r["max_scans"]
            else ", every scan)"
        ),
        f"- Command: `{r['command']}`",
        f"- Machine: {m['nproc']} CPUs ({m['usable_cores']} usable), {m['cpu_model']}; "
        f"torch and peers on {m['threads']} threads; Python {m['python']}; load average at the "
        f"start {', '.join(f'{x:.1f}' for x in m.get('load_average_at_start') or [])}",
        "- Versions: " + ", ".join(f"{k} {v}" for k, v in m["versions"].items()),
        f"- Wall time of the whole benchmark: {r['wall_s']:.0f} s",
        "- CNN estimates (every table): "
        + (
            "the mean of the network on the scans and on their mirror image "
            "(`model.mirror_average`, two forwards a frame; Table I's times are of one)"
            if r.get("mirror_average")
            else "one forward a frame (`model.mirror_average` off)"
        ),
        "",
        "**The paper's figures are on real KITTI (camera-frame ground truth, real Velodyne scans); "
        "ours are on the simulated KITTI-like suite in `data/sim` "
        "(ray-cast HDL-64E, 100 Hz IMU).** "
        "They are printed side by side, labelled *paper (real KITTI)* and *ours (simulated)*, and "
        "are not directly comparable.",
        "",
        "## Models and their training budget",
        "",
    ]
    for name, b in r["models"].items():
        L.append(f"- {name}: {budget_line(b)}")
    L += [
        "",
        "## Test sequences",
        "",
        "The simulated ground truth is the LiDAR's own pose (first scan = identity), so the KITTI "
        "metric is computed in the LiDAR frame, with no `Tr` camera conversion. The devkit's "
        "segments are 100, 200, ..., 800 m long, starting every 10 frames; sequences shorter than "
        "800 m only have the shorter segments (and none below 100 m), so their t_err/r_err average "
        "fewer, shorter segments than KITTI's.",
        "",
        "| sequence | scans | length m | KITTI segments |",
        "|---|---|---|---|",
    ]
    for s, q in seqs.items():
        L.append(f"| {s} | {q['scans']} | {q['length_m']:.0f} | {q.get('segments', 'n/a')} |")
    L += [
        "",
        "## Table I: number of previous frames N",
        "",
        "Errors, pooled KITTI metric on the test sequences. Ours: CNN-t with ground-truth "
        "rotations; CNN-R its rotations with ground-truth translations (t_err and r_err); CNN-Rt "
        "one network for both, each output scored with the other motion from ground truth. The "
        "paper's: the KITTI error of each network, the motion it does not estimate taken from "
        "ground truth (CNN-Rt: both estimated).",
        "",
        "| N | paper (real KITTI) CNN-t % | ours (simulated) CNN-t t_err % "
        "| paper (real KITTI) CNN-R % | ours CNN-R t_err % | ours CNN-R r_err deg/100m "
        "| paper (real KITTI) CNN-Rt % | ours CNN-Rt t_err % | ours CNN-Rt r_err deg/100m |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for N, row in r["table1"].items():
        paper = PAPER_TABLE1.get(int(N), {})
        ours_t = row["t_err_pct"] if isinstance(row["t_err_pct"], str) else _f(row["t_err_pct"])
        cnn_r = row.get("R", {})
        rt = row.get("Rt", {})
        L.append(
            f"| {N} | {_paper(paper.get('cnn_t_pct'))} | {ours_t} "
            f"| {_paper(paper.get('cnn_r_pct'))} | {_ours(cnn_r, 'rotation_t_err_pct')} "
            f"| {_ours(cnn_r, 'r_err_deg_100m')} "
            f"| {_paper(paper.get('cnn_rt_pct'))} | {_ours(rt, 't_err_pct')} "
            f"| {_ours(rt, 'r_err_deg_100m')} |"
        )
    L += [
        "",
        "Forward time per frame of CNN-t: the paper's on its GPU and CPU; ours on the CPU "
        f"({m['threads']} threads, 64 x 360 input, random weights in the evaluated CNN-t's "
        "architecture at every N; *naive* runs every pair through the whole network, "
        "*streaming* caches each frame's first layer as the pipeline does).",
        "",
        "| N | paper (real KITTI) GPU ms | paper (real KITTI) CPU ms | ours CPU naive ms "
        "| ours CPU streaming ms |",
        "|---|---|---|---|---|",
    ]
    for N, row in r["table1"].items():
        paper = PAPER_TABLE1.get(int(N), {})
        L.append(
            f"| {N} | {_paper(paper.get('gpu_ms'), 'd')} | {_paper(paper.get('cpu_ms'), 'd')} "
            f"| {row['naive_ms']:.1f} | {row['streaming_ms']:.1f} |"
        )
    L += [
        "",
        "Our errors exist only for the N that have a trained checkpoint (`--checkpoints N=PATH`, "
        "`--checkpoints-r`, `--checkpoints-rt`).",
        "",
        "## Table II: window W of the rotation classifier",
        "",
    ]
    ours2 = r["table2"] or {}
    if ours2:
        L += [
            "Ours: classifier rotations composed with ground-truth translations (simulated); "
            "axes without a classifier checkpoint contribute no rotation (angle 0). Classifiers: "
            + ", ".join(f"`{c}`" for c in r.get("classifiers", [])),
            "",
            "Mean errors a frame, deg: the whole angle, and roll, pitch and yaw apart.",
        ]
    else:
        L.append(
            "The rotation classifier (Sec. III-C) was not trained in this budget: the paper's "
            "column only."
        )
    L += [
        "",
        "| W | paper (real KITTI) odometry error % | ours t_err % | ours r_err deg/100m "
        "| ours angle | roll | pitch | yaw | ours ms/frame |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    windows = sorted(
        {*ours2, *PAPER_TABLE2_ERR_PCT},
        key=lambda w: (not w.isdigit(), int(w) if w.isdigit() else 0),
    )
    for W in windows:
        paper = _paper(PAPER_TABLE2_ERR_PCT.get(W), ".3f")
        row = ours2.get(W)
        if row is None:
            L.append(f"| {W} | {paper} | — | — | — | — | — | — | — |")
            continue
        axes = " | ".join(
            _f(row.get(f"mean_frame_{n}_err_deg"), ".3f") for n in AXIS_NAMES.values()
        )
        L.append(
            f"| {W} | {paper} | {_f(row['t_err_pct'])} | {_f(row['r_err_deg_100m'], '.3f')} "
            f"| {_f(row['mean_frame_angle_err_deg'], '.3f')} | {axes} "
            f"| {row['ms_per_frame']:.1f} |"
        )
    L += [
        "",
        "## Table III: odometry on the test sequences",
        "",
        "Ours: all rows measured in this run on the same scans. t_err % and r_err deg/100m: "
        "official KITTI metric (LiDAR frame); ATE: RMSE after SE(3) alignment; pooled "
        "t_err/r_err: the mean over all segments of all sequences (devkit), pooled ATE: RMSE over "
        "all poses. scans/s: see the timing note under the tables. The paper's column: its Table "
        "III error (%) of the same method on the real KITTI sequence (the test average under "
        "pooled), and its LOAM figures as rows of their own.",
        "",
    ]
    notes = []
    for c in [*seqs, "pooled"]:
        title = "pooled over " + ", ".join(seqs) if c == "pooled" else f"sequence {c}"
        paper = PAPER_TABLE3.get("test average" if c == "pooled" else c)
        L += [
            f"### {title}",
            "",
            "| method | ours (simulated) t_err % | paper (real KITTI) t_err % "
            "| ours r_err deg/100m | ours ATE RMSE m (SE(3)) | ours scans/s |",
            "|---|---|---|---|---|---|",
        ]
        for key, e in r["table3"].items():
            col = PAPER_COLUMN_OF_ROW.get(key)
            paper_t = _paper(paper[list(PAPER_TABLE3_COLUMNS).index(col)]) if paper and col else "—"
            if not e["available"]:
                why = {"c": "no rotation model given", "f": "no classifier given"}.get(
                    key, "peers skipped"
                )
                L.append(f"| ({key}) {e['method']} | not run ({why}) | {paper_t} | | | |")
                continue
            q = e["pooled"] if c == "pooled" else e["per_sequence"][c]
            L.append(
                f"| ({key}) {e['method']} | {_f(q['t_err_pct'])} | {paper_t} | "
                f"{_f(q['r_err_deg_100m'], '.3f')} | {_f(q['ate_rmse_m'], '.3f')} | "
                f"{_f(q['scans_per_s'], '.1f')} |"
            )
        if paper:
            for col in PAPER_ONLY_ROWS:
                value = _paper(paper[list(PAPER_TABLE3_COLUMNS).index(col)])
                L.append(f"| paper: {PAPER_TABLE3_COLUMNS[col]} | — | {value} | — | — | — |")
        L.append("")
    for key, e in r["table3"].items():
        if e["available"]:
            notes.append(f"({key}) scans/s: {e['timing']}")
    L += ["", *[f"- {x}" for x in notes], ""]
    stage = {s: q.get("stage_s") for s, q in r["table3"]["b"]["per_sequence"].items()}
    if any(stage.values()):
        L += ["Stage seconds of (b), per sequence (`summary.json` stage_s):", ""]
        for s, st in stage.items():
            L.append(f"- {s}: " + ", ".join(f"{k} {v:.2f}" for k, v in (st or {}).items()))
        L.append("")
    L += ["## Trajectories", ""]
    for s in seqs:
        L.append(
            " ".join(
                f"![{s} {k}](traj_{s}_{k}.png)" for k, e in r["table3"].items() if e["available"]
            )
        )
    L += [
        "",
        "Every figure is also in `report.json`; the estimated trajectories (KITTI format, LiDAR "
        "frame) are in `poses/SEQ_ROW.txt`.",
    ]
    return "\n".join(L) + "\n"


def _json_default(o):
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    return str(o)


def write_report(report: dict, out_dir: Path) -> None:
    out_dir.mkdir(parents=True, exist_ok=True)
    with atomic_write(out_dir / "report.json") as f:
        json.dump(report, f, indent=2, default=_json_default)
    with atomic_write(out_dir / "REPORT.md") as f:
        f.write(markdown(report))


def _checkpoint_arg(text: str) -> tuple[int, str]:
    n, _, path = text.partition("=")
    if not n.isdigit() or not path:
        raise argparse.ArgumentTypeError(f"{text!r}: expected N=PATH, e.g. 5=runs/n5/best.pt")
    return int(n), path


def main() -> None:
    from cnnslam.nn.shipped import ROTATION as SHIPPED_ROTATION
    from cnnslam.nn.shipped import TRANSLATION as SHIPPED_TRANSLATION

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--quick",
        action="store_true",
        help=f"first {QUICK_SCANS} scans of each sequence, fewer timing repeats",
    )
    ap.add_argument(
        "--max-scans", type=int, default=None, help="scans per sequence (overrides --quick's)"
    )
    ap.add_argument("--sequences", nargs="+", default=list(TEST_SEQUENCES))
    ap.add_argument(
        "--data", default=str(ROOT / "data" / "sim"), help="folder of NN.mcap + NN.gt_kitti.txt"
    )
    ap.add_argument("--cache-dir", default=str(ROOT / "data" / "cache"), help="encoded-frame cache")
    ap.add_argument("--model", default=None, help="CNN-t checkpoint (default: the shipped one)")
    ap.add_argument(
        "--mirror",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="CNN estimates averaged with the mirror image (default: the map config's "
        "model.mirror_average)",
    )
    ap.add_argument(
        "--rotation-model", default=None, help="CNN-R checkpoint (default: shipped, if any)"
    )
    ap.add_argument(
        "--checkpoints",
        type=_checkpoint_arg,
        nargs="*",
        default=[],
        metavar="N=PATH",
        help="CNN-t checkpoints for Table I",
    )
    for kind in ("r", "rt"):
        ap.add_argument(
            f"--checkpoints-{kind}",
            type=_checkpoint_arg,
            nargs="*",
            default=[],
            metavar="N=PATH",
            help=f"CNN-{'R' if kind == 'r' else 'Rt'} checkpoints for Table I",
        )
    ap.add_argument(
        "--classifier",
        nargs="*",
        default=None,
        help="classifier checkpoints (one per axis) for Table II and row (f) (default: "
        "benchmarks/models/{roll,pitch,yaw}_classifier.pt, those present; none: skip them)",
    )
    ap.add_argument("--windows", type=int, nargs="+", default=[1, 3, 5], help="Table II windows W")
    ap.add_argument("--repeats", type=int, default=None, help="timed runs per Table I figure")
    ap.add_argument("--no-peers", action="store_true", help="skip KISS-ICP and small_gicp")
    ap.add_argument("--out", default=str(ROOT / "benchmarks"))
    ap.add_argument(
        "--rewrite-report",
        action="store_true",
        help="write REPORT.md again from the report.json in --out, measuring nothing",
    )
    args = ap.parse_args()
    logging.basicConfig(level=logging.INFO, format="%(levelname)s: %(message)s")
    if args.rewrite_report:
        out = Path(args.out)
        report = json.loads((out / "report.json").read_text())
        report["paper"] = paper_figures()
        for row in report["table1"].values():  # older reports kept a few paper cells here
            row.pop("paper_cpu_ms", None)
            row.pop("paper_t_err_pct", None)
        write_report(report, out)
        print(f"rewrote {out / 'REPORT.md'} and report.json from {out / 'report.json'}")
        return
    if args.max_scans is None and args.quick:
        args.max_scans = QUICK_SCANS
    if args.repeats is None:
        args.repeats = 3 if args.quick else 10
    args.model = args.model or str(SHIPPED_TRANSLATION)
    if args.mirror is None:
        from cnnslam.config import ModelConfig

        args.mirror = ModelConfig().mirror_average
    if not Path(args.model).is_file():
        raise SystemExit(f"{args.model}: no translation model; pass --model CKPT")
    if args.classifier is None:
        args.classifier = [str(p) for p in SHIPPED_CLASSIFIERS if p.is_file()]
    if args.rotation_model is None and SHIPPED_ROTATION.is_file():
        args.rotation_model = str(SHIPPED_ROTATION)
    report = run_benchmark(args)
    write_report(report, Path(args.out))
    print(markdown(report))
    print(f"wrote {Path(args.out) / 'REPORT.md'} and report.json in {report['wall_s']:.0f} s")


if __name__ == "__main__":
    main()
