# SPDX-License-Identifier: MIT
"""Where a CNN-t's KITTI error lies: its response to the step length, what each error holds.

    .venv/bin/python tools/error_anatomy.py CKPT --data data/sim-long data/sim-fresh \
        --cache-dir data/cache-long data/cache-fresh [--strides 3]

On every log the CNN-t protocol (true rotations, T_n = T_{n-1} [R_gt | t_cnn]), then:
- the response: the estimates' length along the true steps over the true length, in bins of the
  true step, pooled over the logs. With --strides K also for the network fed every k-th frame
  (k = 2..K): the same scenes driven k times as fast. A network that reads the motion from the
  geometry answers 1 in every bin and at every stride.
- oracles: the pooled KITTI error with one kind of error taken away by the ground truth: each
  log's scale, the scale of each run of W frames, the steps of a range of lengths made exact,
  the forward or the sideways and vertical parts made exact, the part of the error along the
  step that is linear in the true turn (roll, pitch and yaw rates) taken away. What an oracle
  leaves is the least any correction of that kind can reach.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from benchmark import compose, encoded, ground_truth  # noqa: E402
from eval_checkpoint import log_arguments, logs, response  # noqa: E402

from cnnslam.evaluation import kitti_odometry_error, kitti_pooled  # noqa: E402
from cnnslam.geometry import so3_log, step_motions  # noqa: E402
from cnnslam.nn.models import TranslationModel  # noqa: E402

RUNS = (400, 200, 100, 50)  # frames per run of the run-scale oracle
MIN_BIN = 20  # fewer frames in a bin: not printed


def strided(model, images, k: int) -> np.ndarray:
    """(F, 3): row n the network's motion of frame n in frame n - k, fed every k-th frame
    (k interleaved streams); NaN for the first frame of each stream."""
    out = np.full((len(images), 3), np.nan)
    for start in range(k):
        model.reset()
        for i in range(start, len(images), k):
            pred = model.push(np.asarray(images[i], dtype=np.float32))
            if pred is not None:
                out[i] = pred[0]
    return out


def scale_per_run(est: np.ndarray, true: np.ndarray, run: int) -> np.ndarray:
    """The estimates of each run of `run` frames scaled to the true path length of the run."""
    out = est.copy()
    for a in range(0, len(est), run):
        s = slice(a, a + run)
        out[s] *= np.linalg.norm(true[s], axis=1).sum() / np.linalg.norm(est[s], axis=1).sum()
    return out


def exact_in_range(est: np.ndarray, true: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """The estimates with the steps of true length in [lo, hi) replaced by the true ones."""
    s = np.linalg.norm(true, axis=1)
    return np.where(((s >= lo) & (s < hi))[:, None], true, est)


def exact_axes(est: np.ndarray, true: np.ndarray, axes) -> np.ndarray:
    """The estimates with the given axes (0 forward, 1 left, 2 up) taken from the true steps."""
    out = est.copy()
    out[:, list(axes)] = true[:, list(axes)]
    return out


def turn_removed(est: np.ndarray, true: np.ndarray, rot: np.ndarray) -> np.ndarray:
    """The estimates less the least-squares fit of their error along the true step on the true
    turn (its rotation vector; rot (F, 3, 3)), without a constant, which the log's scale holds:
    what an input of the turn, as the IMU gives it, could correct at best if the network used it
    linearly (a step read long or short in proportion to the pitch or yaw rate)."""
    s = np.linalg.norm(true, axis=1)
    u = true / np.maximum(s, 1e-9)[:, None]
    along = ((est - true) * u).sum(axis=1)
    X = np.array([so3_log(R) for R in rot])
    coef, *_ = np.linalg.lstsq(X, along, rcond=None)
    return est - (X @ coef)[:, None] * u


ORACLES = (
    [
        ("as estimated", lambda e, t, r: e),
        ("each log's scale", lambda e, t, r: scale_per_run(e, t, len(e))),
    ]
    + [(f"scale of each {w} frames", lambda e, t, r, w=w: scale_per_run(e, t, w)) for w in RUNS]
    + [
        ("steps under 0.6 m exact", lambda e, t, r: exact_in_range(e, t, 0.0, 0.6)),
        ("steps of 0.6-1.2 m exact", lambda e, t, r: exact_in_range(e, t, 0.6, 1.2)),
        ("steps over 1.2 m exact", lambda e, t, r: exact_in_range(e, t, 1.2, np.inf)),
        ("forward exact", lambda e, t, r: exact_axes(e, t, [0])),
        ("sideways and up exact", lambda e, t, r: exact_axes(e, t, [1, 2])),
        ("linear in the turn removed", turn_removed),
    ]
)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    log_arguments(ap)
    ap.add_argument("--strides", type=int, default=1, metavar="K", help="response for k = 1..K")
    args = ap.parse_args()
    if args.strides < 1:
        raise SystemExit(f"--strides: at least 1, found {args.strides}")
    model = TranslationModel.load(args.checkpoint, threads=args.threads)
    rows, w = logs(args)
    per_log = []  # (label, gt poses, {k: estimates (F, 3)}, true steps (F - 1, 4, 4))
    for label, log, cache in rows:
        gt = ground_truth(log, None)
        images = encoded(log, model, cache, len(gt))
        est = {k: strided(model, images, k) for k in range(1, args.strides + 1)}
        per_log.append((label, gt, est, step_motions(gt)[1:]))
        print(f"  {label}: {len(gt)} scans", file=sys.stderr, flush=True)

    print("response (estimate along the true step / true length) by true step (m):")
    for k in range(1, args.strides + 1):
        true = np.concatenate([np.linalg.inv(g[:-k]) @ g[k:] for _, g, _, _ in per_log])[:, :3, 3]
        est = np.concatenate([e[k][k:] for _, _, e, _ in per_log])
        bins = [b for b in response(true, est) if b[2] >= MIN_BIN]
        cells = [f"{lo:.1f}-{hi:.1f} {r:.3f} ({n})" for lo, hi, n, r in bins]
        print(f"  k = {k}: " + ", ".join(cells))

    print(f"\n{'oracle':<28} pooled  " + " ".join(f"{r[0]:>{w}}" for r in rows))
    for name, fix in ORACLES:
        results = []
        for _, gt, est, rel in per_log:
            t = fix(est[1][1:], rel[:, :3, 3], rel[:, :3, :3])
            results.append(kitti_odometry_error(gt, compose(t, rel[:, :3, :3])))
        cells = " ".join(f"{k.t_err_pct:>{w}.2f}" for k in results)
        print(f"{name:<28} {kitti_pooled(results).t_err_pct:>6.2f}  {cells}")


if __name__ == "__main__":
    main()
