# SPDX-License-Identifier: MIT
"""The benchmark report: the paper's Tables I-III beside ours, peers on the same logs, one run.

    .venv/bin/python tools/benchmark.py            # full: every scan of the test sequences
    .venv/bin/python tools/benchmark.py --quick    # a few minutes: the first scans of each
    .venv/bin/python tools/benchmark.py --rewrite-report   # REPORT.md again from report.json

Writes benchmarks/REPORT.md, benchmarks/report.json (every figure) and benchmarks/*.png
(trajectories, top view in the LiDAR frame). The paper's figures are on real KITTI; ours are on
the simulated suite (data/sim), so they sit side by side, never in one column.

Table IV runs `cnnslam map` (defaults, and the paper's path without registration) and the peers
(KISS-ICP, GenZ-ICP, small_gicp) on more logs: simulated 08-10, a tunnel, a highway drive with
dropped sweeps, VLP-16, VLP-32C and OS1-64 drives, and the real HDL-64E clip in
../shared/data/real_city_clip (no ground truth: small_gicp and KISS-ICP are the references).
Missing logs are simulated first, from fixed recipes and seeds: data/sim/NN (the 300-scan test
sequences of configs/dataset/kitti_like.yaml) and `--logs DIR` (EXTRA_LOGS below).

The loop-closure section (issue 38) runs `cnnslam map` with and without loops, KISS-ICP and
KISS-SLAM on simulated drives along the whole real KITTI 00 and 05 trajectories and through a
street of alike blocks (LOOP_LOGS, ~2 MB a scan: keep `--loop-logs-dir` outside the
repository). A run of one section keeps the other's figures from report.json, and `--loop-rows`
/ `--loop-names` merge single rows into it:

    .venv/bin/python tools/benchmark.py --section loops --loop-logs-dir /tmp/loops
    .venv/bin/python tools/benchmark.py --section tables     # Tables I-IV only
"""

from __future__ import annotations

import argparse
import csv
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
    frame_agreement,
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
    "b": "cnnslam map (defaults): CNN-t + IMU prediction refined by small_gicp scan-to-map "
    "registration, GTSAM graph",
    "c": "CNN-R rotation + CNN-t translation (no IMU)",
    "d": "KISS-ICP",
    "e": "small_gicp frame-to-frame GICP",
    "f": "classifier rotation (W = 3) + CNN-t translation (no IMU)",
    "g": "cnnslam map, the paper's path: CNN-t + IMU rotation, GTSAM graph, no registration "
    "(`odometry.registration: false`, `graph.imu_mode: rotation`)",
    "h": "GenZ-ICP",
    "i": "small_gicp scan-to-map VGICP (no CNN, no IMU)",
}
# The rows of Table IV (every log), and what runs them: `cnnslam map` with these config
# overrides, or a peer of cnnslam.evaluation.peers.
MAPPER_ROWS = {
    "b": {},
    "g": {"odometry": {"registration": False}, "graph": {"imu_mode": "rotation"}},
}
PEER_ROWS = {"d": "kiss-icp", "h": "genz-icp", "e": "small-gicp", "i": "small-gicp-vgicp"}
LOG_ROWS = ("b", "g", "d", "h", "e", "i")
# Where a log has no ground truth (the real clip), these rows are the references.
REFERENCE_ROWS = ("e", "d")

# The logs of Table IV beyond the test sequences: simulate_log recipes (30 s, fixed seeds), so
# `--logs DIR` builds the missing ones again, byte for byte.
EXTRA_LOGS = {
    "tunnel": {"world": "tunnel", "sensor": "hdl64e", "seconds": 30.0, "seed": 3},
    "dropped": {
        "world": "highway",
        "sensor": "hdl64e",
        "seconds": 30.0,
        "seed": 14,
        "drive_style": "fast",
        "drop_every": 3,
    },
    "vlp16": {"world": "urban", "sensor": "vlp16", "seconds": 30.0, "seed": 11},
    "vlp32c": {"world": "urban", "sensor": "vlp32c", "seconds": 30.0, "seed": 12},
    "os1-64": {"world": "urban", "sensor": "os1-64", "seconds": 30.0, "seed": 13},
}
EXTRA_LOG_NOTES = {
    "tunnel": "HDL-64E, a long smooth straight tunnel (the geometry is blind along its axis)",
    "dropped": "HDL-64E, highway at speed, every 3rd sweep missing",
    "vlp16": "VLP-16, urban",
    "vlp32c": "VLP-32C, urban",
    "os1-64": "OS1-64, urban",
}
# The loop-closure drives: `cnnslam simulate --trajectory` with its defaults (HDL-64E, urban
# world, traffic, seed 0) along every pose of the real KITTI trajectories (camera frame).
KITTI_POSES = ROOT.parent / "shared" / "data" / "kitti_odometry" / "poses"
LOOP_LOGS = {
    "kitti00": {"trajectory": str(KITTI_POSES / "00.txt")},
    "kitti05": {"trajectory": str(KITTI_POSES / "05.txt")},
    "blocks": {"world": "blocks", "seconds": 60.0, "seed": 2, "drive_style": "straight"},
}
LOOP_LOG_NOTES = {
    "kitti00": "along real KITTI 00 (comes back to many places); scans 1563 and 1564 are "
    "nearly blind (19946 and 1464 points against ~124k)",
    "kitti05": "along real KITTI 05 (comes back to many places)",
    "blocks": "one street block repeated every 40 m, a straight drive that never comes back: "
    "every place recognised is false",
}
LOOP_ROWS = {
    "off": "cnnslam map, loops off (`loops.enabled: false`)",
    "on": "cnnslam map (defaults: loops on)",
    "kiss-icp": "KISS-ICP (odometry only)",
    "kiss-slam": "KISS-SLAM (KISS-ICP, MapClosures loops)",
}
LOOP_MAPPER_CONFIG = {"off": "loops: {enabled: false}\n", "on": ""}
LOOP_TARGETS = {"overhead_pct": 25.0, "peak_rss_mib": 3072.0}  # on the 4541-scan KITTI 00 drive
SECTIONS = ("tables", "loops")
REAL_CLIP = ROOT.parent / "shared" / "data" / "real_city_clip"
REAL_NAME = "real"
# The test sequences as the suite config makes them, cut to SUITE_SCANS scans (data/sim).
SUITE_CONFIG = ROOT / "configs" / "dataset" / "kitti_like.yaml"
SUITE_SCANS = 300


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


def deep_merge(a: dict, b: dict) -> dict:
    """a with b's keys laid over it, nested dicts merged."""
    out = dict(a)
    for k, v in b.items():
        out[k] = (
            deep_merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
        )
    return out


def run_mapper(log: Path, n: int | None, overrides: dict | None = None) -> Run:
    """(b), (g): the `cnnslam map` pipeline, end to end (reading, model loading, encoding,
    registration, graph, map), on its default config with `overrides` (max_scans added)."""
    from cnnslam.config import load_config
    from cnnslam.pipeline import Mapper

    cfg = load_config(None, deep_merge({"input": {"max_scans": n}}, overrides or {}))
    with tempfile.TemporaryDirectory(prefix="cnnslam-bench-") as out:
        mapper = Mapper(cfg, log, out)
        t0 = time.perf_counter()
        summary = mapper.run()
        seconds = time.perf_counter() - t0
    run = Run(mapper.poses, seconds, "end to end, log reading, model loading and map included")
    run.summary = summary.__dict__  # type: ignore[attr-defined]
    return run


def mapper_overrides(args, key: str) -> dict:
    """Config overrides of a mapper row: the row's own, and the models named on the command
    line (none: the shipped ones the defaults pick, per sensor)."""
    model = {}
    if args.model_given:
        model["checkpoint"] = args.model
    if args.rotation_model_given:
        model["rotation_checkpoint"] = args.rotation_model
    if args.mirror_given:
        model["mirror_average"] = args.mirror
    return deep_merge(MAPPER_ROWS[key], {"model": model} if model else {})


def run_peer(name: str, log: Path, n: int | None) -> Run:
    r = PEERS[name](log, max_scans=n, threads=THREADS)
    run = Run(r.poses, r.seconds, "inside the peer, log reading left out")
    run.extra = r.extra  # type: ignore[attr-defined]
    return run


def run_row(args, key: str, log_path: Path, n: int | None) -> Run | str:
    """One Table IV row on one log; the error's text where it fails (the report says so)."""
    try:
        if key in MAPPER_ROWS:
            return run_mapper(log_path, n, mapper_overrides(args, key))
        return run_peer(PEER_ROWS[key], log_path, n)
    except Exception as e:  # one failure must not lose the other rows' figures
        log.warning("row (%s) on %s failed: %s: %s", key, log_path, type(e).__name__, e)
        return f"{type(e).__name__}: {e}"


def run_mapper_process(log: Path, config_yaml: str, n: int | None) -> tuple[Run, dict]:
    """The `cnnslam map` command on a log, in a process of its own so its peak resident memory
    is its own (wait4's ru_maxrss); the Run and the figures of its summary.json."""
    import shutil
    import subprocess

    from cnnslam.io.trajectory import read_kitti_poses

    exe = Path(sys.executable).with_name("cnnslam")
    with tempfile.TemporaryDirectory(prefix="cnnslam-loops-") as tmp:
        cfg, out = Path(tmp) / "config.yaml", Path(tmp) / "out"
        cfg.write_text(config_yaml or "{}\n")
        cmd = [str(exe), "map", str(log), "-o", str(out), "--config", str(cfg)]
        if n is not None:
            cmd += ["--max-scans", str(n)]
        with open(Path(tmp) / "output.txt", "w") as f:
            t0 = time.perf_counter()
            proc = subprocess.Popen(cmd, stdout=f, stderr=subprocess.STDOUT)
            _, status, usage = os.wait4(proc.pid, 0)
            seconds = time.perf_counter() - t0
        proc.returncode = os.waitstatus_to_exitcode(status)
        if proc.returncode:
            tail = (Path(tmp) / "output.txt").read_text()[-2000:]
            raise RuntimeError(f"{shlex.join(cmd)} exited {proc.returncode}: {tail}")
        summary = json.loads((out / "summary.json").read_text())
        poses = read_kitti_poses(out / "poses_kitti.txt")
        candidates = None
        if (out / "loops.csv").is_file():
            with open(out / "loops.csv", newline="") as f:
                candidates = list(csv.DictReader(f))
        shutil.rmtree(out, ignore_errors=True)  # the map of 4541 scans is large
    run = Run(poses, seconds, "the `cnnslam map` command end to end, reading and map included")
    figures = {
        "peak_rss_mib": usage.ru_maxrss / 1024.0,  # KiB on Linux
        "stage_s": summary.get("stage_s"),
        "loops": summary.get("loops"),
        "loop_candidates": candidates,  # loops.csv: every candidate and its verdict
        "wall_s": summary.get("wall_s"),
    }
    return run, figures


def run_loop_row(row: str, log_path: Path, n: int | None) -> tuple[Run, dict]:
    """One row of the loop-closure section on one log."""
    if row in LOOP_MAPPER_CONFIG:
        return run_mapper_process(log_path, LOOP_MAPPER_CONFIG[row], n)
    r = PEERS[row](log_path, max_scans=n, threads=THREADS)
    figures = {"closures": r.extra["closures"]} if "closures" in r.extra else {}
    return Run(r.poses, r.seconds, "inside the peer, log reading left out"), figures


def run_loops(args, previous: dict | None) -> dict:
    """The loop-closure section: every --loop-rows row on every --loop-names log, merged into
    the previous section's figures (rows and logs not run keep theirs, with their command)."""
    section = previous or {"logs": {}, "rows": {}}
    command = " ".join(shlex.quote(a) for a in [sys.executable, *sys.argv])
    logs = ensure_logs(Path(args.loop_logs_dir), {k: LOOP_LOGS[k] for k in args.loop_names})
    out_dir = Path(args.out)
    # Every row's poses beside the logs (thousands of scans each: not for the repository), so
    # the plot of a log holds the rows of earlier runs too.
    poses_dir = Path(args.loop_logs_dir) / "poses"
    poses_dir.mkdir(parents=True, exist_ok=True)
    for name, path in logs.items():
        gt = ground_truth(path, args.max_scans)
        section["logs"][name] = {
            "log": str(path), "scans": len(gt), "length_m": path_length_m(gt),
            "recipe": LOOP_LOGS[name],
        }  # fmt: skip
        for row in args.loop_rows:
            log.info("loops: %s on %s (%d scans)", row, name, len(gt))
            entry = {"command": command, "code": code_state(),
                     "date": dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds"),
                     "load_average_at_start": list(os.getloadavg())}  # fmt: skip
            try:
                run, figures = run_loop_row(row, path, args.max_scans)
            except Exception as e:  # one failure must not lose the other rows' figures
                log.warning("loops: %s on %s failed: %s: %s", row, name, type(e).__name__, e)
                entry["error"] = f"{type(e).__name__}: {e}"
            else:
                sc = score_run(gt, run)
                sc.pop("kitti", None)
                entry.update(sc, **figures)
                write_kitti_poses(poses_dir / f"{name}_{row}.txt", run.poses)
            entry["load_average_at_end"] = list(os.getloadavg())
            section["rows"].setdefault(row, {})[name] = entry
        plot_loop_log(out_dir / f"loops_{name}.png", poses_dir, name, gt)
        for row, per in section["rows"].items():  # earlier runs' rows too, from their poses
            f = poses_dir / f"{name}_{row}.txt"
            if name in per and f.is_file():
                per[name]["worst_step"] = worst_step(gt, f)
    return section


def worst_step(gt: np.ndarray, poses_file: Path) -> dict:
    """The scan step whose translation is farthest from the true one: where an odometry lost
    its way (its m, and the scan it ends at)."""
    from cnnslam.io.trajectory import read_kitti_poses

    est = read_kitti_poses(poses_file)
    if len(est) != len(gt):
        return {}
    err = np.linalg.norm(step_motions(est)[:, :3, 3] - step_motions(gt)[:, :3, 3], axis=1)
    k = int(np.argmax(err))
    return {"m": float(err[k]), "scan": k}  # step_motions()[k]: scan k - 1 to scan k


def plot_loop_log(path: Path, poses_dir: Path, name: str, gt: np.ndarray) -> None:
    """The top view of every row's trajectory on one log, from the poses this run and earlier
    ones left in poses_dir."""
    from cnnslam.io.trajectory import read_kitti_poses

    runs = {}
    for row in LOOP_ROWS:
        f = poses_dir / f"{name}_{row}.txt"
        if f.is_file():
            runs[row] = Run(read_kitti_poses(f), 0.0, "")
    plot_logs(path, gt, runs, LOOP_ROWS, name)


# Logs ----------------------------------------------------------------------------------------


def suite_recipes(sequences) -> dict[str, dict]:
    """simulate_log arguments of the test sequences, as configs/dataset/kitti_like.yaml gives
    them, cut to SUITE_SCANS scans."""
    from cnnslam.simulation.dataset import load_config as load_dataset_config

    seqs = {str(q["name"]): q for q in load_dataset_config(SUITE_CONFIG)["sequences"]}
    out = {}
    for s in sequences:
        if s not in seqs:
            raise SystemExit(f"sequence {s}: not in {SUITE_CONFIG}")
        q = {k: v for k, v in seqs[s].items() if k not in ("name", "split")}
        out[s] = {**q, "max_scans": SUITE_SCANS}
    return out


def ensure_logs(folder: Path, recipes: dict[str, dict]) -> dict[str, Path]:
    """folder/NAME.mcap of every recipe, simulated (with its ground truth) where missing."""
    from cnnslam.simulation import simulate_log
    from cnnslam.simulation.log import gt_path_for

    folder.mkdir(parents=True, exist_ok=True)
    paths = {}
    for name, recipe in recipes.items():
        path = folder / f"{name}.mcap"
        if not (path.is_file() and gt_path_for(path).is_file()):
            log.info("simulating %s: %s", path, recipe)
            t0 = time.perf_counter()
            simulate_log(path, **recipe)
            log.info("simulated %s in %.0f s", path, time.perf_counter() - t0)
        paths[name] = path
    return paths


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
    for mod in ("cnnslam", "torch", "numpy", "gtsam", "kiss_icp", "genz_icp", "small_gicp"):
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
        "code": code_state(),
    }


def code_state() -> dict:
    """The commit the run measured and the files it ran with uncommitted changes."""
    import subprocess

    def git(*a: str) -> str:
        try:
            r = subprocess.run(["git", *a], cwd=ROOT, capture_output=True, text=True, timeout=30)
            return r.stdout.rstrip()  # porcelain lines start with a status column: keep it
        except (OSError, subprocess.SubprocessError):
            return ""

    changed = [line[3:] for line in git("status", "--porcelain", "--", "cnnslam").splitlines()]
    return {"commit": git("rev-parse", "--short", "HEAD"), "uncommitted": changed}


def run_benchmark(args) -> dict:
    """Every measurement of the report, in one process, as a JSON-ready dict (plus plots)."""
    from cnnslam.nn.models import RotationModel, TranslationModel

    t_start = time.perf_counter()
    n = args.max_scans
    out_dir = Path(args.out)
    logs = ensure_logs(Path(args.data), suite_recipes(args.sequences))
    extra_logs = ensure_logs(Path(args.logs), {k: EXTRA_LOGS[k] for k in args.extra_logs})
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
    runs: dict[str, dict[str, Run | str]] = {k: {} for k in rows}
    for s, log_path in logs.items():
        gt = gts[s]
        log.info("Table III: sequence %s (%d scans)", s, len(gt))
        runs["a"][s] = cnn_t_run(args.model, t_model, s)
        for key in table4_rows(args):
            runs[key][s] = run_row(args, key, log_path, n)
        streams = None
        if r_model is not None:
            streams = cnn_streams(log_path, t_model, r_model, len(gt), Path(args.cache_dir))
            runs["c"][s] = run_cnn_r_t(streams)
        if classified and streams is not None:
            runs["f"][s] = run_classifier_r_t(streams, classified[s])
    for key, per_seq in runs.items():
        report["table3"][key] = score_row(rows[key], key, per_seq, gts, out_dir)

    # Table IV: cnnslam map and the peers on every log (the test sequences' runs from above).
    report["logs"], report["table4"] = table4(args, rows, runs, logs, gts, extra_logs, n, out_dir)
    for s in logs:
        report["sequences"][s]["segments"] = report["table3"]["a"]["per_sequence"][s]["segments"]
    report["wall_s"] = round(time.perf_counter() - t_start, 1)
    if hasattr(os, "getloadavg"):
        report["machine"]["load_average_at_end"] = list(os.getloadavg())
    return report


def table4_rows(args) -> tuple[str, ...]:
    """The Table IV rows this run measures (the peers only without --no-peers)."""
    return tuple(k for k in LOG_ROWS if k in MAPPER_ROWS or not args.no_peers)


def summary_figures(summary: dict) -> dict:
    """What the report keeps of a `cnnslam map` summary."""
    keep = ("stage_s", "registered", "degenerate", "rings", "translation_source", "loops")
    out = {k: summary.get(k) for k in keep if summary.get(k) is not None}
    out["warnings"] = [f"{w['message']} (x{w['count']})" for w in summary.get("warnings") or []]
    busy = summary["wall_s"] - sum(summary["stage_s"].get(k, 0.0) for k in ("read", "load"))
    out["processing_scans_per_s"] = summary["scans"] / max(busy, 1e-9)
    return out


def score_run(gt: np.ndarray | None, run: Run | str) -> dict:
    """The figures of one run on one log: its error where it failed; KITTI and ATE where there
    is ground truth; scans/s always."""
    if isinstance(run, str):
        return {"error": run}
    out = {}
    if gt is not None:
        try:
            sc = score(gt, run.poses)
        except ValueError as e:  # a run that lost scans: said, not scored
            return {"error": str(e)}
        out["kitti"] = sc.pop("kitti")
        out.update(sc)
    out["scans_per_s"] = len(run.poses) / max(run.seconds, 1e-9)
    out["seconds"] = run.seconds
    out["path_m"] = path_length_m(run.poses)
    if getattr(run, "summary", None):
        out.update(summary_figures(run.summary))
    ratio = (getattr(run, "extra", None) or {}).get("translation_information_ratio")
    if ratio is not None and len(ratio):
        out["translation_information_ratio_median"] = float(np.median(ratio))
        out["lost"] = run.extra.get("lost")
    return out


def score_row(method: str, key: str, per_seq: dict, gts: dict, out_dir: Path) -> dict:
    """Table III entry of one row: per sequence, then pooled over those that ran."""
    if not per_seq:
        return {"method": method, "available": False}
    ok = [r for r in per_seq.values() if not isinstance(r, str)]
    entry = {
        "method": method,
        "available": True,
        "timing": ok[0].timing if ok else "",
        "per_sequence": {},
    }
    kitti, sq_err, n_poses, seconds, scans = [], 0.0, 0, 0.0, 0
    for s, run in per_seq.items():
        sc = score_run(gts[s], run)
        entry["per_sequence"][s] = sc
        if "error" in sc:
            continue
        kitti.append(sc.pop("kitti"))
        sq_err += sc["ate_rmse_m"] ** 2 * len(run.poses)
        n_poses += len(run.poses)
        seconds += run.seconds
        scans += len(run.poses)
        plot(out_dir / f"traj_{s}_{key}.png", gts[s], run.poses, f"{s}: ({key}) {method}")
        (out_dir / "poses").mkdir(parents=True, exist_ok=True)
        write_kitti_poses(out_dir / "poses" / f"{s}_{key}.txt", run.poses)
    if len(kitti) < len(per_seq):
        entry["pooled"] = {"t_err_pct": None, "r_err_deg_100m": None, "ate_rmse_m": None,
                           "scans_per_s": None, "segments": 0, "incomplete": True}  # fmt: skip
        return entry
    pooled = kitti_pooled(kitti)
    entry["pooled"] = {
        "t_err_pct": _finite(pooled.t_err_pct),
        "r_err_deg_100m": _finite(pooled.r_err_deg_100m),
        "segments": pooled.num_segments,
        "ate_rmse_m": float(np.sqrt(sq_err / max(n_poses, 1))),
        "scans_per_s": scans / max(seconds, 1e-9),
    }
    return entry


def table4(args, rows, runs, logs, gts, extra_logs, n, out_dir):
    """Table IV: rows LOG_ROWS on the test sequences (their Table III runs), the extra logs and
    the real clip. Returns the logs' descriptions and, per row, its figures per log."""
    keys = table4_rows(args)
    described = {}
    for s, path in logs.items():
        described[s] = {"log": str(path), "ground_truth": True, "scans": len(gts[s]),
                        "length_m": path_length_m(gts[s]),
                        "what": f"HDL-64E, along the real KITTI {s} ground truth"}  # fmt: skip
    entries = {k: {"method": rows[k], "per_log": {}} for k in keys}
    for k in keys:
        for s in logs:
            entries[k]["per_log"][s] = {
                kk: v for kk, v in score_run(gts[s], runs[k][s]).items() if kk != "kitti"
            }
    for name, path in extra_logs.items():
        gt = ground_truth(path, n)
        described[name] = {"log": str(path), "ground_truth": True, "scans": len(gt),
                           "length_m": path_length_m(gt), "what": EXTRA_LOG_NOTES[name],
                           "recipe": EXTRA_LOGS[name]}  # fmt: skip
        log.info("Table IV: %s (%d scans)", name, len(gt))
        here = {}
        for k in keys:
            here[k] = run_row(args, k, path, n)
            entries[k]["per_log"][name] = {
                kk: v for kk, v in score_run(gt, here[k]).items() if kk != "kitti"
            }
        plot_logs(out_dir / f"log_{name}.png", gt, here, rows, name)
    if args.real and REAL_CLIP.is_dir():
        here = {k: run_row(args, k, REAL_CLIP, None) for k in keys}
        ref = {r: here[r] for r in REFERENCE_ROWS if r in here and not isinstance(here[r], str)}
        some = next((r for r in here.values() if not isinstance(r, str)), None)
        described[REAL_NAME] = {
            "log": str(REAL_CLIP), "ground_truth": False,
            "scans": len(some.poses) if some else None,
            "length_m": path_length_m(ref["e"].poses) if "e" in ref else None,
            "what": "real HDL-64E scans of a KITTI raw city drive (KITTI folder, no IMU, no "
            "ring field, no ground truth; length: small_gicp GICP's)",
        }  # fmt: skip
        for k in keys:
            sc = score_run(None, here[k])
            if "error" not in sc:
                sc["vs"] = {r: frame_agreement(here[k].poses, ref[r].poses) for r in ref if r != k}
            entries[k]["per_log"][REAL_NAME] = sc
        plot_logs(out_dir / f"log_{REAL_NAME}.png", None, here, rows, REAL_NAME)
    return described, entries


def plot_logs(path: Path, gt: np.ndarray | None, runs: dict, rows: dict, title: str) -> None:
    """Top view (LiDAR frame) of every row's trajectory on one log, over the ground truth, and
    beside it each row's position error (no alignment) along the log."""
    from cnnslam.evaluation.plots import _figure, save_png

    fig = _figure((12.0, 5.0) if gt is not None else (7.0, 5.5))
    ax = fig.add_subplot(1, 2 if gt is not None else 1, 1)
    err_ax = fig.add_subplot(1, 2, 2) if gt is not None else None
    for k, run in runs.items():
        if isinstance(run, str) or not np.all(np.isfinite(run.poses[:, :3, 3])):
            continue
        label = f"({k}) {_short(rows[k])}"
        (line,) = ax.plot(run.poses[:, 0, 3], run.poses[:, 1, 3], "-", lw=1.3, label=label)
        if err_ax is not None and len(run.poses) == len(gt):
            err = np.linalg.norm(run.poses[:, :3, 3] - gt[:, :3, 3], axis=1)
            err_ax.plot(err, "-", lw=1.2, color=line.get_color(), label=label)
    if gt is not None:
        ax.plot(gt[:, 0, 3], gt[:, 1, 3], "k--", lw=1.2, label="ground truth")
        err_ax.set_xlabel("scan")
        err_ax.set_ylabel("position error [m] (no alignment)")
        err_ax.grid(True, alpha=0.3)
        err_ax.set_title(f"{title}: position error")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=7)
    ax.set_title(title)
    save_png(fig, path)


def _short(method: str) -> str:
    return method.split(":")[0] if method.startswith("cnnslam") else method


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


def shared_machine_note(m: dict) -> list[str]:
    """A line where other jobs loaded the machine beyond its cores during the run."""
    loads = [x[0] for x in (m.get("load_average_at_start"), m.get("load_average_at_end")) if x]
    cores = m.get("usable_cores") or m.get("nproc") or 1
    if not loads or max(loads) <= cores:
        return []
    end = m.get("load_average_at_end")
    return [
        f"- **Shared machine**: 1-minute load average {m['load_average_at_start'][0]:.1f} at the "
        "start" + (f", {end[0]:.1f} at the end" if end else "") + f", on {cores} usable cores: "
        "other jobs ran beside the benchmark, so its timings (Table I's ms, every scans/s) are "
        "slower than on an idle machine and compare only within this run; the errors do not "
        "depend on it."
    ]


def markdown(r: dict) -> str:
    m = r["machine"]
    seqs = r["sequences"]
    by = f"Produced by `{r['command']}` ({r['date']})."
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
        f"- Code: commit {m.get('code', {}).get('commit', '?')}"
        + (
            "; with uncommitted changes to " + ", ".join(m["code"]["uncommitted"])
            if m.get("code", {}).get("uncommitted")
            else ""
        ),
        f"- Wall time of the whole benchmark: {r['wall_s']:.0f} s",
        *shared_machine_note(m),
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
        "(ray-cast HDL-64E, 100 Hz IMU), and in Table IV on more simulated logs and a real "
        "clip.** "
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
        by,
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
        by,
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
        by,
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
            if "error" in q or q.get("incomplete"):
                why = q.get("error", "a sequence failed")
                L.append(f"| ({key}) {e['method']} | failed: {why} | {paper_t} | | | |")
                continue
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
    if r.get("table4"):
        L += table4_markdown(r, by)
    if r.get("loops"):
        L += loops_markdown(r["loops"], m.get("usable_cores") or m.get("nproc") or 1)
    L += ["## Trajectories", ""]
    for s in seqs:
        L.append(
            " ".join(
                f"![{s} {k}](traj_{s}_{k}.png)"
                for k, e in r["table3"].items()
                if e["available"] and "error" not in e["per_sequence"].get(s, {})
            )
        )
    if r.get("table4"):
        L += ["", "Table IV, every row on each log (top view, LiDAR frame):", ""]
        L.append(" ".join(f"![{x}](log_{x}.png)" for x in r["logs"] if x not in seqs))
    L += [
        "",
        "Every figure is also in `report.json`; the estimated trajectories (KITTI format, LiDAR "
        "frame) are in `poses/SEQ_ROW.txt`.",
    ]
    return "\n".join(L) + "\n"


def _cell(q: dict, key: str, spec: str) -> str:
    if "error" in q:
        return "failed"
    return _f(q.get(key), spec)


def _speed(q: dict) -> str:
    """scans/s of a run; a mapper's with its rate without log reading and model loading."""
    if "error" in q:
        return "failed"
    if q.get("processing_scans_per_s") is not None:
        return f"{q['scans_per_s']:.1f} ({q['processing_scans_per_s']:.1f})"
    return _f(q.get("scans_per_s"), ".1f")


def table4_markdown(r: dict, by: str) -> list[str]:
    """Table IV (every log: t_err, ATE, scans/s; the real clip against the references) and the
    issue's targets read from it."""
    logs, t4 = r["logs"], r["table4"]
    seqs = list(r["sequences"])
    sim = [x for x, d in logs.items() if d["ground_truth"]]
    head = "| method | " + " | ".join(sim) + " |"
    rule = "|---" * (len(sim) + 1) + "|"
    L = [
        "## Table IV: every log, registration-refined cnnslam map and the peers",
        "",
        by,
        "",
        "All rows in this run, on the same scans. Simulated logs (ground truth: the LiDAR's own "
        "pose); the test sequences are those of Table III, the others 30 s drives of their own "
        "(`--logs`, recipes in `EXTRA_LOGS` of tools/benchmark.py, fixed seeds):",
        "",
        "| log | scans | length m | what | median weakest / strongest translation information "
        "(VGICP) |",
        "|---|---|---|---|---|",
    ]
    vg = t4.get("i", {}).get("per_log", {})
    for x, d in logs.items():
        ratio = vg.get(x, {}).get("translation_information_ratio_median")
        length = _f(d.get("length_m"), ".0f")
        L.append(f"| {x} | {d.get('scans')} | {length} | {d['what']} | {_f(ratio, '.3f')} |")
    pooled_head = f" pooled {', '.join(seqs)} |" if seqs else ""
    L += [
        "",
        "### KITTI t_err % (LiDAR frame; segments of 100-800 m that fit the log)",
        "",
        head[:-1] + "|" + pooled_head,
        rule + ("---|" if seqs else ""),
    ]
    for k, e in t4.items():
        cells = [_cell(e["per_log"].get(x, {"error": "not run"}), "t_err_pct", ".2f") for x in sim]
        pooled = r["table3"].get(k, {}).get("pooled", {}) if seqs else {}
        tail = f" {_f(pooled.get('t_err_pct'))} |" if seqs else ""
        L.append(f"| ({k}) {e['method']} | " + " | ".join(cells) + " |" + tail)
    L += [
        "",
        "### ATE RMSE m (SE(3) alignment)",
        "",
        head,
        rule,
    ]
    for k, e in t4.items():
        cells = [_cell(e["per_log"].get(x, {"error": "not run"}), "ate_rmse_m", ".3f") for x in sim]
        L.append(f"| ({k}) {e['method']} | " + " | ".join(cells) + " |")
    every = list(logs)
    L += [
        "",
        "### scans/s",
        "",
        "cnnslam map: end to end, log reading, model loading and map included (in brackets: "
        "without log reading and model loading); peers: inside the peer, log reading left out. "
        f"{r['machine']['threads']} threads each (GenZ-ICP's package runs on one).",
        "",
        "| method | " + " | ".join(every) + " |",
        "|---" * (len(every) + 1) + "|",
    ]
    for k, e in t4.items():
        cells = [_speed(e["per_log"].get(x, {"error": "not run"})) for x in every]
        L.append(f"| ({k}) {e['method']} | " + " | ".join(cells) + " |")
    if REAL_NAME in logs:
        refs = [k for k in REFERENCE_ROWS if k in t4]
        L += [
            "",
            f"### The real clip ({logs[REAL_NAME]['scans']} real HDL-64E scans, no ground truth)",
            "",
            "Per frame, the step of each row against the step of a reference on the same scans: "
            "median of |t - t_ref| / |t_ref| (step vector) and of ||t| - |t_ref|| / |t_ref| "
            "(step length), in %; path length over the reference's. "
            f"`cnnslam map` runs with no config file ({logs[REAL_NAME]['log']}).",
            "",
            "| method | "
            + " | ".join(f"vs ({k}) step % | vs ({k}) length % | path / ({k})'s" for k in refs)
            + " | path m |",
            "|---" * (3 * len(refs) + 2) + "|",
        ]
        for k, e in t4.items():
            q = e["per_log"].get(REAL_NAME, {"error": "not run"})
            if "error" in q:
                L.append(f"| ({k}) {e['method']} | failed: {q['error']} |")
                continue
            cells = []
            for ref in refs:
                v = q.get("vs", {}).get(ref)
                if v is None:
                    cells += ["—", "—", "—"]
                else:
                    cells += [_f(v["median_step_pct"]), _f(v["median_length_pct"]),
                              _f(v["path_ratio"], ".4f")]  # fmt: skip
            L.append(f"| ({k}) {e['method']} | " + " | ".join(cells) + f" | {_f(q['path_m'])} |")
    notes = []
    for k, e in t4.items():
        for x, q in e["per_log"].items():
            if "error" in q:
                notes.append(f"({k}) on {x} failed: `{q['error']}`")
            for w in q.get("warnings") or []:
                notes.append(f"({k}) on {x}: warning {w}")
            if q.get("lost"):
                notes.append(f"({k}) on {x}: {q['lost']} scans kept the constant-velocity guess")
    if notes:
        L += ["", "Notes of the runs:", "", *[f"- {x}" for x in notes]]
    L += ["", *targets_markdown(r), ""]
    return L


def _t4(r: dict, key: str, log_name: str, what: str):
    q = r["table4"].get(key, {}).get("per_log", {}).get(log_name, {})
    return None if "error" in q else q.get(what)


def _ratio(a, b) -> str:
    return f"{a / b:.2f}x" if a is not None and b else "n/a"


def targets_markdown(r: dict) -> list[str]:
    """Issue 37's targets, each against the figures of Table IV (row b: cnnslam map)."""
    L = [
        "### Targets (issue 37) against these figures",
        "",
        "| target | figures | met |",
        "|---|---|---|",
    ]

    def yes(ok) -> str:
        return "n/a" if ok is None else ("yes" if ok else "**no**")

    seqs = list(r["sequences"])
    if seqs:
        b = r["table3"].get("b", {}).get("pooled", {}).get("t_err_pct")
        d = r["table3"].get("d", {}).get("pooled", {}).get("t_err_pct")
        ok = None if b is None or d is None else b <= 0.5 * d
        L.append(
            f"| simulated {', '.join(seqs)}: pooled t_err <= half of KISS-ICP's "
            f"| (b) {_f(b)} %, (d) KISS-ICP {_f(d)} % ({_ratio(b, d)}) | {yes(ok)} |"
        )
    if "tunnel" in r["logs"]:
        b, d, h = (_t4(r, k, "tunnel", "t_err_pct") for k in ("b", "d", "h"))
        ok = None if b is None else b <= 2.0 and all(x is None or x >= 3 * b for x in (d, h))
        L.append(
            f"| tunnel: t_err <= 2 %, KISS-ICP's and GenZ-ICP's several times larger "
            f"| (b) {_f(b)} %, (d) {_f(d)} % ({_ratio(d, b)}), (h) {_f(h)} % ({_ratio(h, b)}) "
            f"| {yes(ok)} |"
        )
    if "dropped" in r["logs"]:
        b, d = (_t4(r, k, "dropped", "t_err_pct") for k in ("b", "d"))
        ok = None if b is None else b <= 2.0
        L.append(
            f"| dropped sweeps: t_err <= 2 % (KISS-ICP's given) | (b) {_f(b)} %, "
            f"(d) {_f(d)} % | {yes(ok)} |"
        )
    for x in ("vlp16", "vlp32c", "os1-64"):
        if x in r["logs"]:
            b = _t4(r, "b", x, "t_err_pct")
            L.append(
                f"| {x}: t_err <= 2 % with the defaults | (b) {_f(b)} % "
                f"| {yes(None if b is None else b <= 2.0)} |"
            )
    if REAL_NAME in r["logs"]:
        vs = _t4(r, "b", REAL_NAME, "vs") or {}
        parts, oks = [], []
        for ref in REFERENCE_ROWS:
            v = vs.get(ref)
            if v is None:
                continue
            parts.append(
                f"vs ({ref}): step {_f(v['median_step_pct'])} %, path {_f(v['path_ratio'], '.4f')}"
            )
            oks.append(v["median_step_pct"] <= 2.0 and abs(v["path_ratio"] - 1.0) <= 0.01)
        L.append(
            "| real clip: per-frame median within 2 % of small_gicp and KISS-ICP, path within "
            f"1 %, no config | (b) {'; '.join(parts) or 'n/a'} "
            f"| {yes(all(oks) if oks else None)} |"
        )
    speeds = []
    for x in r["logs"]:
        b, d = _t4(r, "b", x, "scans_per_s"), _t4(r, "d", x, "scans_per_s")
        if b is not None and d:
            speeds.append(f"{x} {b / d:.2f}x")
    L.append(
        "| speed: cnnslam map end to end >= 1.5x KISS-ICP's scans/s (same log, same run) "
        f"| (b) / (d) here: {', '.join(speeds) or 'n/a'} (tools/bench_pipeline.py measures it "
        "on its own) | see bench_pipeline |"
    )
    return L


def loop_cost(sec: dict, name: str) -> dict:
    """What loop closure adds to `cnnslam map` on one log: its stage (with the extra graph
    optimisation time) over the rest of the same run, and the wall time against the run
    without loops."""
    on = sec["rows"].get("on", {}).get(name, {})
    off = sec["rows"].get("off", {}).get(name, {})
    out: dict = {}
    if on.get("stage_s"):
        extra = on["stage_s"].get("loops", 0.0)
        if off.get("stage_s"):
            extra += on["stage_s"].get("optimize", 0.0) - off["stage_s"].get("optimize", 0.0)
        out["stage_s"] = extra
        out["stage_pct"] = 100.0 * extra / max(on["seconds"] - extra, 1e-9)
    if on.get("seconds") and off.get("seconds"):
        out["wall_pct"] = 100.0 * (on["seconds"] / off["seconds"] - 1.0)
    return out


def loops_markdown(sec: dict, cores: int) -> list[str]:
    """The loop-closure section: every row on each KITTI-trajectory drive, what closing loops
    costs, and issue 38's targets read from the figures."""
    entries = [e for per in sec["rows"].values() for e in per.values()]
    commands = sorted({e["command"] for e in entries})
    commits = sorted({e["code"]["commit"] for e in entries})
    dirty = sorted({f for e in entries for f in e["code"].get("uncommitted", [])})
    dates = sorted(e["date"] for e in entries)
    L = [
        "## Loop closure: simulated drives along the real KITTI 00 and 05 trajectories",
        "",
        "Produced by "
        + (
            f"`{commands[0]}`"
            if len(commands) == 1
            else "these commands, each of some rows (`--loop-rows`, `--loop-names`), merged: "
            + "; ".join(f"`{c}`" for c in commands)
        )
        + f" ({dates[0]} to {dates[-1]}; commit {', '.join(commits)}"
        + (f"; uncommitted changes to {', '.join(dirty)}" if dirty else "")
        + ").",
        "",
        "Simulated HDL-64E logs (recipes in `LOOP_LOGS` of tools/benchmark.py; the KITTI ones "
        "`cnnslam simulate --trajectory` with its defaults: urban world, traffic, seed 0, every "
        "pose of the real trajectory; ground truth the LiDAR's own pose). ATE: RMSE after SE(3) "
        "alignment; t_err, r_err: the KITTI metric (LiDAR "
        "frame, segments of 100-800 m); loops: accepted of candidates (KISS-SLAM: its accepted "
        "closures); worst step error: the scan step farthest from the true step (where an "
        "odometry lost its way). Seconds: `cnnslam map` the command end to end (reading, model "
        "loading, map) in a process of its own, whose peak resident memory (ru_maxrss) is "
        "given; the peers inside the peer, log reading left out.",
        "",
        "| log | scans | length m | what |",
        "|---|---|---|---|",
    ]
    for name, d in sec["logs"].items():
        L.append(
            f"| {name} | {d['scans']} | {d['length_m']:.0f} | {LOOP_LOG_NOTES.get(name, '')} |"
        )
    loaded = [
        x[0]
        for e in entries
        for x in (e.get("load_average_at_start"), e.get("load_average_at_end"))
        if x
    ]
    if loaded and max(loaded) > cores:
        L += [
            "",
            f"- **Shared machine**: 1-minute load average up to {max(loaded):.1f} on {cores} "
            "cores at the start or end of these runs: other jobs ran beside them, so seconds "
            "are slower than on an idle machine; the errors do not depend on it.",
        ]
    for name in sec["logs"]:
        L += [
            "",
            f"### {name}",
            "",
            "| method | ATE RMSE m (SE(3)) | t_err % | r_err deg/100m | loops "
            "| worst step error m (at scan) | seconds | scans/s | peak RSS MiB |",
            "|---|---|---|---|---|---|---|---|---|",
        ]
        for row, method in LOOP_ROWS.items():
            q = sec["rows"].get(row, {}).get(name)
            if q is None:
                L.append(f"| {method} | not run | | | | | | | |")
                continue
            if "error" in q:
                L.append(f"| {method} | failed: {q['error'][:200]} | | | | | | | |")
                continue
            ws = q.get("worst_step") or {}
            worst = f"{ws['m']:.3f} ({ws['scan']})" if ws else "n/a"
            lp = q.get("loops")
            loops = (
                f"{lp['accepted']} / {lp['candidates']}"
                if lp
                else (str(q["closures"]) if "closures" in q else "—")
            )
            L.append(
                f"| {method} | {_f(q['ate_rmse_m'], '.3f')} | {_f(q['t_err_pct'], '.3f')} "
                f"| {_f(q['r_err_deg_100m'], '.4f')} | {loops} | {worst} | {q['seconds']:.0f} "
                f"| {q['scans_per_s']:.1f} | {_f(q.get('peak_rss_mib'), '.0f')} |"
            )
        cost = loop_cost(sec, name)
        if cost:
            L += [
                "",
                f"Loop closure's cost on {name}: "
                + (
                    f"its stage and the longer optimisation {cost['stage_s']:.1f} s, "
                    f"{cost['stage_pct']:.1f} % over the rest of the run"
                    if "stage_s" in cost
                    else ""
                )
                + (
                    f"; end to end {cost['wall_pct']:+.1f} % against the run without loops"
                    if "wall_pct" in cost
                    else ""
                )
                + ".",
            ]
        L += ["", f"![{name}](loops_{name}.png)"]
    L += ["", "### Targets (issue 38) against these figures", "", "| target | figures | met |"]
    L.append("|---|---|---|")

    def get(row: str, name: str, key: str):
        q = sec["rows"].get(row, {}).get(name, {})
        return None if "error" in q else q.get(key)

    def yes(ok) -> str:
        return "n/a" if ok is None else ("yes" if ok else "**no**")

    for name in (x for x in sec["logs"] if x.startswith("kitti")):
        on, slam = get("on", name, "ate_rmse_m"), get("kiss-slam", name, "ate_rmse_m")
        off, icp = get("off", name, "ate_rmse_m"), get("kiss-icp", name, "ate_rmse_m")
        ok = None if on is None or slam is None else on < slam
        L.append(
            f"| {name}: ATE with loops below KISS-SLAM's | with loops {_f(on, '.3f')} m, "
            f"KISS-SLAM {_f(slam, '.3f')} m (without loops {_f(off, '.3f')} m, KISS-ICP "
            f"{_f(icp, '.3f')} m) | {yes(ok)} |"
        )
    if "kitti00" in sec["logs"]:
        cost = loop_cost(sec, "kitti00")
        pct = cost.get("stage_pct")
        ok = None if pct is None else pct <= LOOP_TARGETS["overhead_pct"]
        L.append(
            f"| kitti00: loop closure adds <= {LOOP_TARGETS['overhead_pct']:.0f} % to the run "
            f"time | its stage {_f(pct, '.1f')} % of the rest of the run (end to end against "
            f"the run without loops {_f(cost.get('wall_pct'), '+.1f')} %) | {yes(ok)} |"
        )
        rss = get("on", "kitti00", "peak_rss_mib")
        ok = None if rss is None else rss <= LOOP_TARGETS["peak_rss_mib"]
        L.append(
            f"| kitti00: peak memory <= 3 GB | with loops {_f(rss, '.0f')} MiB (without "
            f"{_f(get('off', 'kitti00', 'peak_rss_mib'), '.0f')} MiB) | {yes(ok)} |"
        )
    if "blocks" in sec["logs"]:
        on, off = get("on", "blocks", "ate_rmse_m"), get("off", "blocks", "ate_rmse_m")
        lp = get("on", "blocks", "loops") or {}
        ok = None if on is None else lp.get("accepted") == 0 or (off is not None and on <= off)
        L.append(
            f"| blocks: no accepted loop, or ATE no worse than without loops "
            f"| {lp.get('accepted', 'n/a')} of {lp.get('candidates', 'n/a')} candidates "
            f"accepted; ATE {_f(on, '.3f')} m with loops, {_f(off, '.3f')} m without "
            f"| {yes(ok)} |"
        )
    return L + [""]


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
    ap.add_argument(
        "--no-peers", action="store_true", help="skip KISS-ICP, GenZ-ICP and small_gicp"
    )
    ap.add_argument(
        "--logs",
        default=str(ROOT / "data" / "logs"),
        help="folder of the Table IV logs (NAME.mcap + NAME.gt_kitti.txt); missing ones are "
        "simulated there from their recipes (EXTRA_LOGS)",
    )
    ap.add_argument(
        "--extra-logs",
        nargs="*",
        default=list(EXTRA_LOGS),
        choices=list(EXTRA_LOGS),
        metavar="NAME",
        help=f"Table IV logs beyond the test sequences (default: all of {', '.join(EXTRA_LOGS)}; "
        "none: give the option alone)",
    )
    ap.add_argument(
        "--real",
        action=argparse.BooleanOptionalAction,
        default=True,
        help=f"Table IV on the real clip {REAL_CLIP} (where present)",
    )
    ap.add_argument(
        "--section",
        choices=["all", *SECTIONS],
        default=None,
        help="what to measure: tables (I-IV), loops (the KITTI 00/05 drives), all (default; "
        "--quick: tables); the section not run keeps its figures from report.json",
    )
    ap.add_argument(
        "--loop-logs-dir",
        default=str(ROOT / "data" / "logs"),
        help="folder of the loop-closure logs (LOOP_LOGS, simulated there where missing)",
    )
    ap.add_argument(
        "--loop-names", nargs="+", default=list(LOOP_LOGS), choices=list(LOOP_LOGS),
        help="loop-closure logs to run",
    )  # fmt: skip
    ap.add_argument(
        "--loop-rows", nargs="+", default=list(LOOP_ROWS), choices=list(LOOP_ROWS),
        help="loop-closure rows to run (the others keep their figures)",
    )  # fmt: skip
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
    out = Path(args.out)
    previous = (
        json.loads((out / "report.json").read_text()) if (out / "report.json").is_file() else None
    )
    section = args.section or ("tables" if args.quick else "all")
    sections = SECTIONS if section == "all" else (section,)
    if "tables" not in sections:
        if previous is None:
            raise SystemExit(f"{out / 'report.json'}: none to merge the loops into; run the tables")
        report = previous
        report["loops"] = run_loops(args, previous.get("loops"))
        write_report(report, out)
        print("\n".join(loops_markdown(report["loops"], os.cpu_count() or 1)))
        print(f"wrote the loop-closure section into {out / 'REPORT.md'} and report.json")
        return
    # What the command line named: only those reach `cnnslam map`'s config, so the mapper rows
    # run the defaults (their per-sensor model choice included) unless told otherwise.
    args.model_given = args.model is not None
    args.rotation_model_given = args.rotation_model is not None
    args.mirror_given = args.mirror is not None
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
    if "loops" in sections:
        report["loops"] = run_loops(args, (previous or {}).get("loops"))
    elif previous and previous.get("loops"):
        report["loops"] = previous["loops"]
    write_report(report, Path(args.out))
    print(markdown(report))
    print(f"wrote {Path(args.out) / 'REPORT.md'} and report.json in {report['wall_s']:.0f} s")


if __name__ == "__main__":
    main()
