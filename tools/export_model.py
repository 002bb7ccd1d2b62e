# SPDX-License-Identifier: MIT
"""Strip a training checkpoint to what inference needs (no optimizer state) for shipping.

.venv/bin/python tools/export_model.py runs/train-t/last.pt cnnslam/weights/cnn_t.pt --half

--half stores the weights as float16 (half the file; loading casts them back to float32) and
prints the largest change it makes to the outputs on a random input, to check it is harmless.
--fc-rank R stores the first fully connected layer (nearly all the weights) as its best rank-R
product (SVD): a regression network of a few MB. The change to the outputs is printed too;
fine-tune the factored file (init_from, network.fc_rank: R) when it matters.
--n-previous N grows a regression network to N previous frames; the new pairs' weights start at
zero, so the file gives the old outputs until fine-tuned (init_from, network.n_previous: N).
--extra-convs K deepens a regression network's CNN part to K residual convolutions after its last
pooling; the new ones start as the identity (init_from, network.extra_convs: K). --mid-convs K
does the same before its last convolution (network.mid_convs: K). --linear-depth CAP adds the
depth itself, capped at CAP m, as a fourth input of the first layer, its weights zero
(network.linear_depth_m: CAP); with --depth-xy as x and y along each cell's bearing
(network.linear_depth_xy: true). --column-stride S makes it read frames of S times as many
columns (R / S degrees; the file's encoder says so) through a first layer of width 3 S and
stride S, each kernel column spread over the S fine ones it covers (network.column_stride: S).
--filled-mask adds each frame's mask of the cells with points (not interpolated) as an input of
the first layer, its weights zero (network.filled_mask: true).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import torch

from cnnslam.nn.checkpoint import load_network, save_checkpoint
from cnnslam.nn.regression import OdometryNet


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("checkpoint", type=Path, help="training checkpoint (last.pt / best.pt)")
    ap.add_argument("output", type=Path, help="shipped file to write")
    ap.add_argument("--recipe", default="configs/train/default.yaml", help="recorded in the meta")
    ap.add_argument("--half", action="store_true", help="store float16 weights")
    ap.add_argument("--fc-rank", type=int, default=0, help="factor the first FC layer to rank R")
    ap.add_argument("--n-previous", type=int, default=0, help="grow to N previous frames")
    ap.add_argument("--extra-convs", type=int, default=0, help="deepen to K residual convs")
    ap.add_argument("--mid-convs", type=int, default=0, help="K residual convs before the last")
    ap.add_argument("--linear-depth", type=float, default=0.0, help="read the depth, cap CAP m")
    ap.add_argument("--depth-xy", action="store_true", help="that depth as x and y")
    ap.add_argument("--column-stride", type=int, default=0, help="read R / S degree columns")
    ap.add_argument("--filled-mask", action="store_true", help="read where cells hold points")
    ap.add_argument(
        "--widths", type=int, nargs="+", default=None, help="widen the convolutions to W1 W2 .."
    )
    args = ap.parse_args()
    net, ckpt = load_network(args.checkpoint)
    meta = dict(ckpt.meta, exported_from=str(args.checkpoint), recipe=args.recipe)
    meta.pop("weights_dtype", None)  # a float16 file is loaded as float32
    growths = (
        args.fc_rank,
        args.n_previous,
        args.extra_convs,
        args.mid_convs,
        args.linear_depth,
        args.column_stride,
        args.filled_mask,
        args.widths,
    )
    if any(growths) and not isinstance(net, OdometryNet):
        raise SystemExit(
            f"{args.checkpoint}: --fc-rank, --n-previous, --extra-convs, --mid-convs,"
            " --linear-depth, --column-stride, --filled-mask, --widths: for regression networks"
        )
    encoder = dict(ckpt.encoder)
    # Function-preserving growths of a regression network, in this order.
    for value, grow, done in (
        (args.n_previous, lambda n, v: n.with_previous(v), "grown to N = {}: new pairs' weights 0"),
        (args.extra_convs, lambda n, v: n.deepened(extra_convs=v), "{} extra convs, the identity"),
        (args.mid_convs, lambda n, v: n.deepened(mid_convs=v), "{} mid convs, the identity"),
        (
            args.linear_depth,
            lambda n, v: n.with_linear_depth(v, args.depth_xy),
            "depth read to {} m, weights 0",
        ),
        (
            args.column_stride,
            lambda n, v: n.with_column_stride(v),
            "column stride {}: each kernel column spread over the fine ones",
        ),
        (args.filled_mask, lambda n, v: n.with_filled_mask(), "filled mask read, weights 0"),
        (args.widths, lambda n, v: n.widened(v), "widened to {}: new channels copy old ones"),
    ):
        if value:
            try:
                net = grow(net, value)
            except ValueError as e:
                raise SystemExit(f"{args.checkpoint}: {e}") from None
            print(done.format(value))
    if args.column_stride:
        encoder["resolution_deg"] = ckpt.encoder["resolution_deg"] / args.column_stride
    c = net.config
    # One random input for both checks: N+1 frames, or a classifier's M_{n-1} and 4 candidates.
    if isinstance(net, OdometryNet):
        probe = (torch.rand(2, c.n_previous + 1, 3, c.n_rings, c.cols) * 3,)
    else:
        probe = (
            torch.rand(2, 3, c.n_rings, c.cols) * 3,
            torch.rand(2, 4, 3, c.n_rings, c.cols) * 3,
        )

    def outputs(n) -> torch.Tensor:
        with torch.no_grad():
            out = n.eval()(*probe)
        return out[0] if isinstance(out, tuple) else out  # regression: the mean

    if args.fc_rank:
        try:
            small = net.factored(args.fc_rank)
        except ValueError as e:
            raise SystemExit(f"{args.checkpoint}: {e}") from None
        change = float((outputs(small) - outputs(net)).abs().max())
        print(f"rank {args.fc_rank} changes the outputs by at most {change:.2e}")
        net = small
    if args.half:
        meta["weights_dtype"] = "float16"
        ref = outputs(net)
        net.half().float()  # the weights rounded to float16, as a loader will see them
        change = float((outputs(net) - ref).abs().max())
        print(f"float16 weights change the outputs by at most {change:.2e}")
        net.half()
    save_checkpoint(args.output, net, encoder, meta)
    size_mb = args.output.stat().st_size / 1e6
    print(f"wrote {args.output} ({size_mb:.1f} MB): {net.config.to_dict()} encoder {encoder}")
    print(f"meta: { {k: meta[k] for k in list(meta)[:12]} }")


if __name__ == "__main__":
    main()
