# SPDX-License-Identifier: MIT
"""The weighted mean of the weights of networks of one architecture (a "model soup").

    .venv/bin/python tools/average_weights.py cnnslam/weights/cnn_t.pt \
        runs/finetune-t-n2-deep2-dist3/ema.pt -o runs/soup.pt --weights 0.5 0.5 [--half]

A fine-tune of a network stays in the basin of the loss it started in, so the mean of the two
weight sets is a network of its own that can err less than either (an average of outputs costs
a forward per network; this one costs one; for session 22's fine-tune it did not, see
cnnslam/weights/README.md). The weights are normalised to sum to 1; integer buffers
(BatchNorm's step counts) are the first file's. The output keeps the first file's encoder and
metadata and records the sources and weights; --half stores float16 as tools/export_model.py
does, --recipe names the config recorded in the metadata.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from cnnslam.errors import CheckpointError
from cnnslam.nn.checkpoint import load_network, save_checkpoint


def average_state(states: list[dict], weights: list[float]) -> dict:
    """sum_i w_i state_i (w normalised), float tensors only; other entries from states[0]."""
    total = float(sum(weights))
    if len(states) != len(weights) or len(states) < 2:
        raise ValueError("need two or more networks and one weight for each")
    if any(w < 0 for w in weights) or total <= 0:
        raise ValueError(f"weights must be non-negative with a positive sum, got {weights}")
    out = {}
    for k, v in states[0].items():
        if not v.is_floating_point():
            out[k] = v.clone()
            continue
        acc = sum(w * s[k].double() for s, w in zip(states, weights, strict=True))
        out[k] = (acc / total).to(v.dtype)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("checkpoints", nargs="+", type=Path, help="two or more checkpoints")
    ap.add_argument("-o", "--output", type=Path, required=True, help="the averaged file")
    ap.add_argument("--weights", nargs="+", type=float, help="one per checkpoint (default equal)")
    ap.add_argument("--half", action="store_true", help="store float16 weights")
    ap.add_argument("--recipe", default=None, help="recorded in the meta")
    args = ap.parse_args()
    weights = args.weights or [1.0] * len(args.checkpoints)
    try:
        loaded = [load_network(p) for p in args.checkpoints]
    except CheckpointError as e:
        raise SystemExit(str(e)) from None
    (net, first), rest = loaded[0], loaded[1:]
    # The built configs, so that a file written before an option existed compares equal.
    arch = net.config.to_dict()
    for p, (n, c) in zip(args.checkpoints[1:], rest, strict=True):
        if n.config.to_dict() != arch or c.encoder != first.encoder:
            raise SystemExit(
                f"{p}: another architecture or encoder than {args.checkpoints[0]} "
                f"({n.config.to_dict()} {c.encoder} against {arch} {first.encoder})"
            )
    try:
        state = average_state([n.state_dict() for n, _ in loaded], weights)
    except ValueError as e:
        raise SystemExit(f"average_weights: {e}") from None
    net.load_state_dict(state)
    meta = dict(first.meta, averaged_from=[str(p) for p in args.checkpoints], weights=weights)
    meta.pop("weights_dtype", None)
    if args.recipe:
        meta["recipe"] = args.recipe
    if args.half:
        meta["weights_dtype"] = "float16"
        net.half()
    save_checkpoint(args.output, net, first.encoder, meta)
    print(f"wrote {args.output} ({args.output.stat().st_size / 1e6:.1f} MB): weights {weights}")


if __name__ == "__main__":
    main()
