# SPDX-License-Identifier: MIT
"""How well the simulator transfers: CNN-t on the two real KITTI scans against their ground truth.

.venv/bin/python tools/kitti_transfer.py [--model CKPT] [--seq-dir KITTI_SEQUENCE_DIR]
    [--intensity-scales 0 0.5 2]

--intensity-scales: the estimate again with the intensity channel of both scans scaled, which
shows how much of it the network reads from the reflectance (the simulator's is not KITTI's).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from cnnslam.factories import SHIPPED_TRANSLATION
from cnnslam.geometry import inv_pose
from cnnslam.io.kitti import KittiOdometryReader
from cnnslam.nn.models import TranslationModel

DEFAULT_SEQ = Path(__file__).resolve().parents[1].parent / "shared/data/kitti_odometry/sequences/00"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--model", type=Path, default=SHIPPED_TRANSLATION)
    ap.add_argument("--seq-dir", type=Path, default=DEFAULT_SEQ)
    ap.add_argument("--intensity-scales", type=float, nargs="*", default=[], metavar="S")
    args = ap.parse_args()
    reader = KittiOdometryReader(args.seq_dir)
    scans = list(reader)[:2]
    gt = reader.ground_truth()
    model = TranslationModel.load(args.model, threads=2)
    enc = model.encoder()
    a, b = (enc.encode_scan(s) for s in scans)
    t, cov = model.predict_pair(a, b)
    t_gt = (inv_pose(gt.T[0]) @ gt.T[1])[:3, 3]
    sigma = np.sqrt(np.diag(cov))
    print(f"model: {args.model}")
    print(f"scans: {args.seq_dir} frames {reader.frame_indices[:2]}")
    print(f"{'':12}{'x fwd m':>10}{'y left m':>10}{'z up m':>10}{'|t| m':>10}")
    print(f"{'ground truth':12}" + "".join(f"{v:10.3f}" for v in (*t_gt, np.linalg.norm(t_gt))))
    print(f"{'CNN-t':12}" + "".join(f"{v:10.3f}" for v in (*t, np.linalg.norm(t))))
    print(f"{'CNN sigma':12}" + "".join(f"{v:10.3f}" for v in sigma))
    err = np.linalg.norm(t - t_gt)
    print(f"error {err:.3f} m ({100 * err / np.linalg.norm(t_gt):.1f} % of the step)")
    for k in args.intensity_scales:
        a2, b2 = a.copy(), b.copy()
        a2[2] *= k
        b2[2] *= k
        t2 = model.predict_pair(a2, b2)[0]
        label = f"intens. x{k:g}"
        print(f"{label:12}" + "".join(f"{v:10.3f}" for v in (*t2, np.linalg.norm(t2))))


if __name__ == "__main__":
    main()
