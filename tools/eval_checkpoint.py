# SPDX-License-Identifier: MIT
"""A regression checkpoint on simulated logs, the other motion from ground truth.

    .venv/bin/python tools/eval_checkpoint.py cnnslam/weights/cnn_t.pt [--sequences 08 09 10]
    .venv/bin/python tools/eval_checkpoint.py cnnslam/weights/cnn_t.pt \
        --refine cnnslam/weights/cnn_t_refine.pt --data data/sim-long data/sim-fresh \
        --cache-dir data/cache-long data/cache-fresh     # several sets of logs, pooled together

CNN-t (the paper's protocol): poses T_n = T_{n-1} [R_gt | t_cnn], scored with the official KITTI
metric per log and pooled, plus the path-length ratio (predicted / true distance: a scale bias
shows here first), the per-frame translation error and its mean per axis (the bias). --refine:
each translation refined by the refining CNN-t on the older frames warped by the estimate and the
true rotation, as `cnnslam map` refines it. --mirror: each estimate the mean over the frames and
their mirror image (model.mirror_average).
CNN-R: T_n = T_{n-1} [R_cnn | t_gt], the KITTI rotation error and the per-frame angle error.
Encoded frames are cached per log (--cache-dir), so a second run takes seconds.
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
        "--refine", metavar="CKPT",
        help="CNN-t: each translation refined by this network on frames warped by the estimate",
    )  # fmt: skip
    args = ap.parse_args()
    kind = load_checkpoint(args.checkpoint).net_config.get("kind", "t")
    rows, w = logs(args)
    if "R" in kind:
        eval_rotation(args, rows, w)
    if "t" not in kind:
        return
    model = TranslationModel.load(args.checkpoint, threads=args.threads, mirror=args.mirror)
    refiner = None
    if args.refine:
        refiner = TranslationModel.load(args.refine, threads=args.threads)
    results = []
    head = ("seq", "scans", "t_err %", "r_err", "len ratio", "frame err m", "bias x y z m")
    widths = (w, 6, 8, 7, 9, 11, 22)
    print(" ".join(f"{h:>{n}}" for h, n in zip(head, widths, strict=True)))
    for s, log, cache in rows:
        gt = ground_truth(log, None)
        est = run_cnn_t_gt_rotation(log, model, gt, cache).poses
        if refiner is not None:
            steps_est = step_motions(est)
            images = encoded(log, refiner, cache, len(gt))
            steps_est = refine_translations(refiner, images, steps_est)
            est = compose(steps_est[1:, :3, 3], steps_est[1:, :3, :3])
        k = kitti_odometry_error(gt, est)
        results.append(k)
        step_gt = np.linalg.inv(gt[:-1]) @ gt[1:]
        step_est = np.linalg.inv(est[:-1]) @ est[1:]
        d_gt = np.linalg.norm(step_gt[:, :3, 3], axis=1)
        d_est = np.linalg.norm(step_est[:, :3, 3], axis=1)
        diff = step_est[:, :3, 3] - step_gt[:, :3, 3]
        frame = np.linalg.norm(diff, axis=1).mean()
        bias = " ".join(f"{b:+.3f}" for b in diff.mean(axis=0))  # a scene's systematic error
        print(
            f"{s:>{w}} {len(gt):>6} {k.t_err_pct:>8.2f} {k.r_err_deg_100m:>7.3f} "
            f"{d_est.sum() / d_gt.sum():>9.4f} {frame:>11.4f} {bias:>22}"
        )
    p = kitti_pooled(results)
    print(f"pooled t_err {p.t_err_pct:.2f} %  r_err {p.r_err_deg_100m:.3f} deg/100m "
          f"({p.num_segments} segments)")  # fmt: skip


if __name__ == "__main__":
    main()
