# SPDX-License-Identifier: MIT
"""A regression checkpoint on the simulated test sequences, the other motion from ground truth.

    .venv/bin/python tools/eval_checkpoint.py runs/train-t/last.pt [--sequences 08 09 10] [--mirror]
    .venv/bin/python tools/eval_checkpoint.py CKPT --data data/sim-long data/sim-fresh \
        --cache-dir data/cache-long data/cache-fresh     # several sets of logs, pooled together

CNN-t (the paper's protocol): poses T_n = T_{n-1} [R_gt | t_cnn], scored with the official KITTI
metric per sequence and pooled, plus the path-length ratio (predicted / true distance: a scale
bias shows here first), the per-frame translation error and its mean per axis (the bias), and
the drift of the forward error: the RMS over every run of 100 scans of its summed error along
the true motion (m), which persistent errors make grow with the run and independent ones with
its square root only.
CNN-R: T_n = T_{n-1} [R_cnn | t_gt], the KITTI rotation error and the per-frame angle error.
Quick (cached encodings, a few seconds), for use during training. --mirror: each estimate the
mean over the frames and their mirror image (config model.mirror_average).
--world-scale S: the scale response of a CNN-t. Every frame is the encoding of its world scaled
by S about the sensor (encoding.scaled_world: heights and depths times S), so the true motion is
S times the logged one; the estimates are divided by S before scoring. A network that reads the
motion from the geometry keeps the path ratio at 1; one that reads it from what the scene looks
like (its prior) moves it towards 1 / S.
--by-speed: CNN-t's response per bin of the true step length over all the logs: the estimates'
length along the true steps over the true length, as in error_anatomy.py; a reading of its speed
response (configs/dataset/test_speed.yaml).
--stretches K: each log cut into K equal runs of frames, with each run's path ratio, mean true
step and grade (rise over its true path): where a log's scale error lies, and on what ground.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from benchmark import (  # noqa: E402
    ROOT,
    TEST_SEQUENCES,
    cnn_r_gt_translation,
    compose,
    encoded,
    ground_truth,
    run_cnn_t_gt_rotation,
)

from cnnslam.evaluation import kitti_odometry_error, kitti_pooled  # noqa: E402
from cnnslam.geometry import step_motions  # noqa: E402
from cnnslam.io.trajectory import write_kitti_poses  # noqa: E402
from cnnslam.lidar.encoding import scaled_world  # noqa: E402
from cnnslam.nn.checkpoint import load_checkpoint  # noqa: E402
from cnnslam.nn.models import RotationModel, TranslationModel, refine_translations  # noqa: E402


def logs(args) -> tuple[list[tuple[str, Path, Path]], int]:
    """(row label, log, cache folder) of every sequence in every --data folder, and the width
    of the label column."""
    if len(args.cache_dir) not in (1, len(args.data)):
        raise SystemExit("--cache-dir: one folder, or one for each --data folder")
    caches = args.cache_dir * len(args.data) if len(args.cache_dir) == 1 else args.cache_dir
    out = []
    for d, c in zip(args.data, caches, strict=True):
        for s in args.sequences:
            log = Path(d) / f"{s}.mcap"
            if not log.is_file():
                raise SystemExit(f"{log}: no such log (build it with cnnslam dataset)")
            out.append((s if len(args.data) == 1 else f"{Path(d).name}/{s}", log, Path(c)))
    return out, max(4, *(len(r[0]) for r in out))


class ScaledWorld:
    """A TranslationModel shown every frame's world scaled by `scale`; its estimates divided by
    it, so that they are comparable with the logged motion."""

    def __init__(self, model, scale: float) -> None:
        self.model, self.scale = model, float(scale)

    def __getattr__(self, name: str):
        return getattr(self.model, name)

    def push(self, image: np.ndarray):
        out = self.model.push(scaled_world(image, self.scale))
        return None if out is None else (out[0] / self.scale, out[1] / self.scale**2)


STEP_BINS_M = (0.0, 0.3, 0.6, 0.9, 1.2, 1.5, 2.0, 2.5, 3.5)  # error_anatomy.py
SPEED_BINS_M = (0.0, 0.5, 1.0, 1.5, 1.8, 2.1, 2.5, np.inf)  # --by-speed


def response(true: np.ndarray, est: np.ndarray, bins=STEP_BINS_M) -> list[tuple]:
    """(lo, hi, frames, ratio) per bin of the true step length: the estimates' length along the
    true steps over the true length; frames with no estimate (NaN) are left out."""
    ok = np.isfinite(est).all(axis=1)
    true, est = true[ok], est[ok]
    s = np.linalg.norm(true, axis=1)
    along = (est * true).sum(axis=1) / np.maximum(s, 1e-9)
    rows = []
    for lo, hi in zip(bins[:-1], bins[1:], strict=True):
        m = (s >= lo) & (s < hi)
        if m.any():
            rows.append((lo, hi, int(m.sum()), float(along[m].sum() / s[m].sum())))
    return rows


def speed_table(true: np.ndarray, est: np.ndarray) -> list[str]:
    """Rows of `response` over SPEED_BINS_M: true and estimated steps (F, 3), m a sweep."""
    rows = [f"{'step m':>11} {'steps':>6} {'ratio':>7}"]
    for lo, hi, n, ratio in response(true, est, SPEED_BINS_M):
        label = f"{lo:.1f}-{hi:.1f}" if np.isfinite(hi) else f">= {lo:.1f}"
        rows.append(f"{label:>11} {n:>6} {ratio:>7.4f}")
    return rows


def stretches(true: np.ndarray, est: np.ndarray, z: np.ndarray, k: int) -> list[tuple]:
    """(first frame, frames, path ratio, mean true step m, grade) of each of k equal runs of
    frames: true and estimated steps (F, 3), the true heights z (F + 1,) in the world. The grade
    is the rise over the run's true path; where a log's scale error lies, and on what ground."""
    d_gt, d_est = np.linalg.norm(true, axis=1), np.linalg.norm(est, axis=1)
    rows = []
    for run in np.array_split(np.arange(len(true)), k):
        if not len(run):
            continue
        path = d_gt[run].sum()
        rise = z[run[-1] + 1] - z[run[0]]
        ratio = d_est[run].sum() / path if path > 0 else np.nan
        grade = rise / path if path > 0 else np.nan
        rows.append((int(run[0]), len(run), float(ratio), float(d_gt[run].mean()), float(grade)))
    return rows


def eval_rotation(args, rows, w: int) -> None:
    model = RotationModel.load(args.checkpoint, threads=args.threads, mirror=args.mirror)
    results = []
    print(f"{'seq':>{w}} {'scans':>6} {'r_err deg/100m':>15} {'frame err deg':>14} "
          f"{'roll':>7} {'pitch':>7} {'yaw':>7}")  # fmt: skip
    for s, log, cache in rows:
        gt = ground_truth(log, None)
        k, err, rpy = cnn_r_gt_translation(log, model, gt, cache)
        results.append(k)
        axes = " ".join(f"{e:>7.4f}" for e in rpy.mean(axis=0))
        print(f"{s:>{w}} {len(gt):>6} {k.r_err_deg_100m:>15.3f} {np.mean(err):>14.4f} {axes}")
    p = kitti_pooled(results)
    print(f"pooled r_err {p.r_err_deg_100m:.3f} deg/100m  t_err {p.t_err_pct:.2f} % "
          f"({p.num_segments} segments)")  # fmt: skip


def log_arguments(ap: argparse.ArgumentParser) -> None:
    """The checkpoint and the logs to score it on (read by `logs`), and the CPU threads."""
    ap.add_argument("checkpoint")
    ap.add_argument("--sequences", nargs="+", default=list(TEST_SEQUENCES))
    ap.add_argument("--data", nargs="+", default=[str(ROOT / "data" / "sim")])
    ap.add_argument("--cache-dir", nargs="+", default=[str(ROOT / "data" / "cache")])
    ap.add_argument("--threads", type=int, default=2)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    log_arguments(ap)
    ap.add_argument("--mirror", action="store_true", help="average with the mirror image")
    ap.add_argument(
        "--world-scale", type=float, default=1.0, metavar="S",
        help="CNN-t: the frames of a world S times as large, estimates divided by S",
    )  # fmt: skip
    ap.add_argument(
        "--by-speed", action="store_true",
        help="CNN-t: the response per bin of the true step length, over all the logs",
    )  # fmt: skip
    ap.add_argument(
        "--stretches", type=int, default=0, metavar="K",
        help="CNN-t: each log's path ratio, mean step and grade in K equal runs of frames",
    )  # fmt: skip
    ap.add_argument(
        "--refine", metavar="CKPT",
        help="CNN-t: each translation refined by this network on frames warped by the estimate",
    )  # fmt: skip
    ap.add_argument("--refine-iterations", type=int, default=1, metavar="K")
    ap.add_argument(
        "--save-poses", metavar="DIR",
        help="CNN-t: write each log's estimated poses there, KITTI format (evo_traj kitti)",
    )  # fmt: skip
    args = ap.parse_args()
    if args.stretches < 0:
        raise SystemExit(f"--stretches: a number of runs >= 0, found {args.stretches}")
    if args.world_scale <= 0:
        raise SystemExit(f"--world-scale: a positive factor, found {args.world_scale}")
    kind = load_checkpoint(args.checkpoint).net_config.get("kind", "t")
    rows, w = logs(args)
    if "R" in kind:
        eval_rotation(args, rows, w)
    if "t" not in kind:
        return
    model = TranslationModel.load(args.checkpoint, threads=args.threads, mirror=args.mirror)
    if args.world_scale != 1.0:
        model = ScaledWorld(model, args.world_scale)
    refiner = None
    if args.refine:
        refiner = TranslationModel.load(args.refine, threads=args.threads)
    results, steps, runs_of = [], [], []
    head = ("seq", "scans", "t_err %", "r_err", "len ratio", "frame err m", "bias x y z m", "drift")
    widths = (w, 6, 8, 7, 9, 11, 22, 6)
    print(" ".join(f"{h:>{n}}" for h, n in zip(head, widths, strict=True)))
    for s, log, cache in rows:
        gt = ground_truth(log, None)
        est = run_cnn_t_gt_rotation(log, model, gt, cache).poses
        if refiner is not None:
            steps_est = step_motions(est)
            images = encoded(log, refiner, cache, len(gt))
            steps_est = refine_translations(refiner, images, steps_est, args.refine_iterations)
            est = compose(steps_est[1:, :3, 3], steps_est[1:, :3, :3])
        if args.save_poses:
            out = Path(args.save_poses) / f"{s.replace('/', '_')}.txt"
            out.parent.mkdir(parents=True, exist_ok=True)
            write_kitti_poses(out, est)
        k = kitti_odometry_error(gt, est)
        results.append(k)
        step_gt = np.linalg.inv(gt[:-1]) @ gt[1:]
        step_est = np.linalg.inv(est[:-1]) @ est[1:]
        d_gt = np.linalg.norm(step_gt[:, :3, 3], axis=1)
        d_est = np.linalg.norm(step_est[:, :3, 3], axis=1)
        steps.append((step_gt[:, :3, 3], step_est[:, :3, 3]))
        if args.stretches:
            runs_of.append((s, stretches(*steps[-1], gt[:, 2, 3], args.stretches)))
        diff = step_est[:, :3, 3] - step_gt[:, :3, 3]
        frame = np.linalg.norm(diff, axis=1).mean()
        bias = " ".join(f"{b:+.3f}" for b in diff.mean(axis=0))  # a scene's systematic error
        along = (diff * step_gt[:, :3, 3]).sum(axis=1) / np.maximum(d_gt, 1e-6)
        runs = np.convolve(along, np.ones(min(100, len(along))), "valid")
        drift = np.sqrt(np.mean(runs**2))
        print(
            f"{s:>{w}} {len(gt):>6} {k.t_err_pct:>8.2f} {k.r_err_deg_100m:>7.3f} "
            f"{d_est.sum() / d_gt.sum():>9.4f} {frame:>11.4f} {bias:>22} {drift:>6.2f}"
        )
    p = kitti_pooled(results)
    print(f"pooled t_err {p.t_err_pct:.2f} %  r_err {p.r_err_deg_100m:.3f} deg/100m "
          f"({p.num_segments} segments)")  # fmt: skip
    if args.by_speed:
        print("\n".join(speed_table(*(np.concatenate(a) for a in zip(*steps, strict=True)))))
    for s, rows_k in runs_of:
        print(f"\n{s}: {'from':>6} {'frames':>6} {'ratio':>7} {'step m':>7} {'grade %':>7}")
        pad = " " * (len(s) + 1)
        for first, n, ratio, step, grade in rows_k:
            print(f"{pad} {first:>6} {n:>6} {ratio:>7.4f} {step:>7.2f} {100 * grade:>+7.1f}")


if __name__ == "__main__":
    main()
