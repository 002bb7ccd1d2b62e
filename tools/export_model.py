# SPDX-License-Identifier: MIT
"""Strip a training checkpoint to what inference needs (no optimizer state), for shipping or for
the next step of a recipe (recipes/README.md); cnnslam.training.export does the work.

    .venv/bin/python tools/export_model.py runs/train-t/last.pt runs/model.pt --half

--half stores the weights as float16 (half the file; loading casts them back to float32).
--fc-rank R stores the first fully connected layer (nearly all the weights) as its best rank-R
product (SVD). --extra-convs K deepens a regression network's CNN part to K residual
convolutions after its last pooling, --mid-convs K to K before its last convolution; the new ones
start as the identity. The largest change each of --fc-rank and --half makes to the outputs on a
random input is printed.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from cnnslam.errors import CheckpointError
from cnnslam.training.export import export_checkpoint


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("checkpoint", type=Path, help="training checkpoint (last.pt, ema.pt, ...)")
    ap.add_argument("output", type=Path, help="file to write")
    ap.add_argument("--recipe", help="the training config, recorded in the metadata")
    ap.add_argument("--half", action="store_true", help="store float16 weights")
    ap.add_argument("--fc-rank", type=int, default=0, help="factor the first FC layer to rank R")
    ap.add_argument(
        "--extra-convs", type=int, default=0, help="K residual convs after the last pooling"
    )
    ap.add_argument(
        "--mid-convs", type=int, default=0, help="K residual convs before the last conv"
    )
    args = ap.parse_args()
    try:
        out = export_checkpoint(
            args.checkpoint, args.output, args.recipe, args.half,
            args.fc_rank, args.extra_convs, args.mid_convs,
        )  # fmt: skip
    except CheckpointError as e:
        raise SystemExit(str(e)) from None
    if out.rank_change is not None:
        print(f"rank {args.fc_rank} changes the outputs by at most {out.rank_change:.2e}")
    if out.half_change is not None:
        print(f"float16 weights change the outputs by at most {out.half_change:.2e}")
    size_mb = out.path.stat().st_size / 1e6
    print(f"wrote {out.path} ({size_mb:.1f} MB): {out.net_config}")


if __name__ == "__main__":
    main()
