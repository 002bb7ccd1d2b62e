# SPDX-License-Identifier: MIT
"""Strip a training checkpoint to what inference needs (no optimizer state) for shipping.

.venv/bin/python tools/export_model.py runs/train-default/last.pt cnnslam/weights/cnn_rt.pt
"""

from __future__ import annotations

import argparse
from pathlib import Path

from cnnslam.nn.checkpoint import load_network, save_checkpoint


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("checkpoint", type=Path, help="training checkpoint (last.pt / best.pt)")
    ap.add_argument("output", type=Path, help="shipped file to write")
    ap.add_argument("--recipe", default="configs/train/default.yaml", help="recorded in the meta")
    args = ap.parse_args()
    net, ckpt = load_network(args.checkpoint)
    meta = dict(ckpt.meta, exported_from=str(args.checkpoint), recipe=args.recipe)
    save_checkpoint(args.output, net, ckpt.encoder, meta)
    size_mb = args.output.stat().st_size / 1e6
    print(f"wrote {args.output} ({size_mb:.1f} MB): {ckpt.net_config} encoder {ckpt.encoder}")
    print(f"meta: { {k: meta[k] for k in list(meta)[:12]} }")


if __name__ == "__main__":
    main()
