# SPDX-License-Identifier: MIT
"""Forward time per frame of CNN-t for N = 1, 2, 3, 5, 7 previous frames (paper Table I).

Naive: every pair (M_n, M_{n-k}) through the whole network. Streaming: the first layer of each
frame computed once and cached (TranslationModel.push). Also times the encoding of a 120k-point
64-ring scan. Random weights, the paper's plain layers by default; --like CKPT times the
architecture of a checkpoint (its widths, BatchNorm, factored FC, extra convolutions) at each N.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import torch

from cnnslam.lidar.encoding import Encoder
from cnnslam.nn.models import TranslationModel
from cnnslam.nn.parts import NetConfig
from cnnslam.nn.regression import OdometryNet

PAPER_CPU_MS = {1: 65, 2: 194, 3: 393, 5: 987, 7: 1873}  # Table I, CPU column


def _best_ms(fn, repeats: int) -> float:
    fn()  # warm-up
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return 1e3 * float(np.median(times))


def bench_model(n: int, rings: int, repeats: int, arch: dict | None = None) -> tuple[float, float]:
    """(naive, streaming) milliseconds per frame for N = n; arch: NetConfig fields (a
    checkpoint's architecture) other than N and the ring count."""
    torch.manual_seed(0)
    fields = {k: v for k, v in (arch or {}).items() if k not in ("n_previous", "n_rings")}
    net = OdometryNet(NetConfig(**{**fields, "n_previous": n, "n_rings": rings})).eval()
    enc = {"n_rings": rings, "resolution_deg": 1.0, "height_norm_m": 3.0, "min_depth_m": 1.0}
    model = TranslationModel(net, enc)
    frames = np.random.default_rng(0).normal(size=(n + 1, 3, rings, 360)).astype(np.float32)
    part = net.cnn

    def naive():
        # Recompute both frames of every pair: first layer on the 6-channel stack each time.
        with torch.inference_mode():
            x = torch.from_numpy(frames)
            ff = part.frame_features
            feats = [part.pairs(ff(x[-1:]), ff(x[n - k : n + 1 - k])) for k in range(1, n + 1)]
            net.head(torch.stack(feats, 1))

    for f in frames:
        model.push(f)
    return _best_ms(naive, repeats), _best_ms(lambda: model.push(frames[-1]), repeats)


def bench_encode(repeats: int) -> float:
    rng = np.random.default_rng(0)
    n = 120_000
    xyz = (rng.normal(size=(n, 3)) * 20).astype(np.float32)
    inten = rng.random(n, dtype=np.float32)
    ring = rng.integers(0, 64, n).astype(np.int16)
    enc = Encoder(64)
    return _best_ms(lambda: enc.encode(xyz, inten, ring), repeats)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, default=2, help="torch intra-op threads")
    ap.add_argument("--rings", type=int, default=64, help="rows of the encoded matrix")
    ap.add_argument("--repeats", type=int, default=10, help="timed runs per figure (median)")
    ap.add_argument("--n", type=int, nargs="+", default=[1, 2, 3, 5, 7], help="values of N")
    ap.add_argument("--like", metavar="CKPT", help="time this checkpoint's architecture")
    args = ap.parse_args()
    arch = None
    if args.like:
        from cnnslam.errors import CheckpointError
        from cnnslam.nn.checkpoint import load_checkpoint

        try:
            arch = load_checkpoint(args.like).net_config
        except CheckpointError as e:
            raise SystemExit(str(e)) from None
        if arch.get("kind") == "classifier":
            raise SystemExit(f"{args.like}: a classifier; --like takes a regression network")
    torch.set_num_threads(args.threads)
    print(f"encode 120k points, 64 x 360: {bench_encode(args.repeats):.2f} ms")
    what = f"the architecture of {args.like}" if args.like else "the paper's plain layers"
    print(f"CNN-t forward per frame, {args.rings} x 360, {args.threads} threads, {what}")
    print(f"{'N':>3} {'naive ms':>10} {'streaming ms':>13} {'paper CPU ms':>13}")
    for n in args.n:
        naive, stream = bench_model(n, args.rings, args.repeats, arch)
        print(f"{n:>3} {naive:>10.1f} {stream:>13.1f} {PAPER_CPU_MS.get(n, float('nan')):>13}")


if __name__ == "__main__":
    main()
