# SPDX-License-Identifier: MIT
"""How well the simulator transfers: CNN-t on the two real KITTI scans against their ground truth.

.venv/bin/python tools/kitti_transfer.py [--model CKPT] [--seq-dir SEQ_DIR] [--refine [CKPT]]

--refine: the estimate refined (nn.models.refine_translations) on the older scan warped by it and
the true rotation; with two scans the older one also stands in for the frame before it.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from cnnslam.geometry import inv_pose, make_pose
from cnnslam.io.kitti import KittiOdometryReader
from cnnslam.nn import shipped
from cnnslam.nn.models import TranslationModel, refine_translations

DEFAULT_SEQ = Path(__file__).resolve().parents[1].parent / "shared/data/kitti_odometry/sequences/00"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--model", type=Path, default=shipped.TRANSLATION)
    ap.add_argument("--seq-dir", type=Path, default=DEFAULT_SEQ)
    ap.add_argument("--refine", type=Path, nargs="?", const=shipped.REFINER, metavar="CKPT")
    args = ap.parse_args()
    reader = KittiOdometryReader(args.seq_dir)
    scans = list(reader)[:2]
    gt = reader.ground_truth()
    model = TranslationModel.load(args.model, threads=2)
    enc = model.encoder()
    a, b = (enc.encode_scan(s) for s in scans)
    t, cov = model.predict_pair(a, b)
    rel = inv_pose(gt.T[0]) @ gt.T[1]
    t_gt = rel[:3, 3]
    sigma = np.sqrt(np.diag(cov))
    print(f"model: {args.model}")
    print(f"scans: {args.seq_dir} frames {reader.frame_indices[:2]}")
    print(f"{'':12}{'x fwd m':>10}{'y left m':>10}{'z up m':>10}{'|t| m':>10}")
    print(f"{'ground truth':12}" + "".join(f"{v:10.3f}" for v in (*t_gt, np.linalg.norm(t_gt))))
    print(f"{'CNN-t':12}" + "".join(f"{v:10.3f}" for v in (*t, np.linalg.norm(t))))
    print(f"{'CNN sigma':12}" + "".join(f"{v:10.3f}" for v in sigma))
    err = np.linalg.norm(t - t_gt)
    print(f"error {err:.3f} m ({100 * err / np.linalg.norm(t_gt):.1f} % of the step)")
    if args.refine:
        refiner = TranslationModel.load(args.refine, threads=2)
        steps = np.tile(np.eye(4), (refiner.n_previous + 1, 1, 1))
        steps[-1] = make_pose(rel[:3, :3], t)
        frames = np.stack([a] * refiner.n_previous + [b])
        t2 = refine_translations(refiner, frames, steps)[-1, :3, 3]
        print(f"{'refined':12}" + "".join(f"{v:10.3f}" for v in (*t2, np.linalg.norm(t2))))
        err = np.linalg.norm(t2 - t_gt)
        print(f"refined error {err:.3f} m ({100 * err / np.linalg.norm(t_gt):.1f} % of the step)")


if __name__ == "__main__":
    main()
