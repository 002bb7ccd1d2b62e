# SPDX-License-Identifier: MIT
"""A CNN-t on encoded drive sets (`cnnslam dataset --encoded`): how closely it fits each.

    .venv/bin/python tools/eval_encoded.py cnnslam/weights/cnn_t.pt data/enc data/enc-extra4 \
        data/enc-val [--max-drives 25]

Per set: the drives scored (evenly spaced over the sorted names, at most --max-drives), their
sweeps, the mean per-sweep translation error (m), the path ratio (estimated / true distance,
pooled over the set). Each drive is read with the trainer's loader (`load_encoded`), so a set of
another encoder layout than the model's is refused. To ask whether a model has learned its
training places, compare sets built alike (e.g. extra4 against extra5): sets of different kinds
of drive differ by more than that.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from cnnslam.errors import CnnSlamError
from cnnslam.training.datasets import ENCODED_SUFFIX, load_encoded


def drives(folder: Path, max_drives: int) -> list[Path]:
    """The encoded drives (*.images.npy with their .motion.npy) of a set, evenly spaced."""
    found = sorted(folder.glob(f"*{ENCODED_SUFFIX}"))
    if not found:
        raise SystemExit(f"{folder}: no *.images.npy drives (see cnnslam dataset --encoded)")
    pick = np.unique(np.linspace(0, len(found) - 1, min(max_drives, len(found))).astype(int))
    return [found[i] for i in pick]


def score_set(model, paths: list[Path]) -> dict:
    """Mean sweep error (m), path ratio and sweep count of `model` (a TranslationModel: encoder,
    reset, push) over the drives; motion row f is frame f in frame f - 1 (row 0: none)."""
    encoder = model.encoder()
    errs, d_est, d_gt = [], 0.0, 0.0
    for p in paths:
        try:
            seq = load_encoded(p, encoder)
        except (CnnSlamError, OSError, ValueError) as e:
            raise SystemExit(f"{p}: {e}") from None
        model.reset()
        est = [model.push(np.asarray(f, dtype=np.float32)) for f in seq.images]
        t = np.array([e[0] for e in est if e is not None]).reshape(-1, 3)
        gt = seq.motion[len(seq.images) - len(t) :, :3, 3]
        errs.append(np.linalg.norm(t - gt, axis=1))
        d_est += float(np.linalg.norm(t, axis=1).sum())
        d_gt += float(np.linalg.norm(gt, axis=1).sum())
    e = np.concatenate(errs) if errs else np.zeros(0)
    return {
        "drives": len(paths),
        "sweeps": int(e.size),
        "frame_err_m": float(e.mean()) if e.size else float("nan"),
        "path_ratio": d_est / d_gt if d_gt > 0 else float("nan"),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("checkpoint")
    ap.add_argument("sets", nargs="+", type=Path, help="folders of encoded drives")
    ap.add_argument("--max-drives", type=int, default=25, help="drives scored per set")
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    if args.max_drives < 1:
        raise SystemExit(f"--max-drives: at least 1, found {args.max_drives}")
    from cnnslam.nn.models import TranslationModel

    try:
        model = TranslationModel.load(args.checkpoint, threads=args.threads)
    except CnnSlamError as e:
        raise SystemExit(f"{args.checkpoint}: {e}") from None
    w = max(4, *(len(str(s)) for s in args.sets))
    print(f"{'set':>{w}} {'drives':>6} {'sweeps':>6} {'frame err m':>11} {'path ratio':>10}")
    for s in args.sets:
        r = score_set(model, drives(s, args.max_drives))
        print(f"{str(s):>{w}} {r['drives']:>6} {r['sweeps']:>6} {r['frame_err_m']:>11.4f} "
              f"{r['path_ratio']:>10.4f}")  # fmt: skip


if __name__ == "__main__":
    main()
