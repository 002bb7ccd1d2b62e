# SPDX-License-Identifier: MIT
"""Do older frames hold motion that a CNN-t misses? A linear probe of its CNN part's features.

    .venv/bin/python tools/probe_far_pairs.py [CKPT] --fit 'data/enc-val/*.images.npy' \
        --data data/sim-long data/sim-fresh --cache-dir data/cache-long data/cache-fresh

Each pair (n, n-k), k = 1..K, goes through the network's CNN part (paper Sec. III-B) and is
reduced to a code by the first fully connected layer's own projections of the network's pairs
(48 numbers each for a rank-48 layer). The network's translation residual is regressed on its
estimate and the codes of pairs 1..N (the network's own) or 1..K (with the older frames): ridge
regression, lambda by cross-validation over the --fit drives (encoded, `cnnslam dataset
--encoded`; use drives the network was not trained on). The corrected estimates then go through
the KITTI metric on the test logs (ground-truth rotation, as tools/eval_checkpoint.py). If the
older pairs lower neither the frame error nor t_err, the CNN part does not encode their motion
in a form a fully connected head could read, and growing N needs the CNN part trained with it.
"""

from __future__ import annotations

import argparse
import glob
import sys
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parent))

from benchmark import ROOT, TEST_SEQUENCES, compose, encoded, ground_truth, stream  # noqa: E402
from eval_checkpoint import logs  # noqa: E402

from cnnslam.evaluation import kitti_odometry_error, kitti_pooled  # noqa: E402
from cnnslam.nn.checkpoint import load_network  # noqa: E402
from cnnslam.nn.models import TranslationModel  # noqa: E402
from cnnslam.nn.regression import OdometryNet  # noqa: E402
from cnnslam.training.datasets import load_encoded  # noqa: E402


class Probe:
    """Estimates and pair codes of a regression network for frames with K older frames."""

    def __init__(self, path: str, k_max: int, threads: int) -> None:
        torch.set_num_threads(threads)
        net, _ = load_network(path)
        if not isinstance(net, OdometryNet) or net.config.kind != "t":
            raise SystemExit(f"{path}: a CNN-t checkpoint is needed")
        self.net = net.float().eval()
        self.n, self.k_max = net.config.n_previous, k_max
        if k_max < self.n:
            raise SystemExit(f"--pairs {k_max}: the network already takes {self.n}")
        c, h, w = net.config.feature_shape()
        fc = net.head[2].weight.detach().float()  # [rank or hidden, N * c*h*w]
        self.proj = torch.cat(fc.split(c * h * w, dim=1), dim=0).T  # one block per own pair

    @torch.no_grad()
    def __call__(self, frames: torch.Tensor) -> tuple[np.ndarray, np.ndarray]:
        """[B, K+1, 3, H, W], oldest first -> the network's estimates [B, 3] and the codes of
        pairs k = 1..K [B, K, code]."""
        cur = frames[:, -1]
        feats = [
            self.net.cnn.pair_input(cur, frames[:, -1 - k]).flatten(1)
            for k in range(1, self.k_max + 1)
        ]
        mean = self.net.head(torch.stack(feats[: self.n], 1)).chunk(2, dim=1)[0]
        codes = torch.stack([f @ self.proj for f in feats], 1)
        return mean.numpy(), codes.numpy()

    def samples(self, images, motion) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Frame indices n >= K of a drive (one longer than K frames), estimates, codes and
        true translations."""
        idx = np.arange(self.k_max, len(images))
        est, codes = [], []
        for i in range(0, len(idx), 64):
            b = idx[i : i + 64]
            x = np.stack([np.asarray(images[j - self.k_max : j + 1], np.float32) for j in b])
            e, c = self(torch.from_numpy(x))
            est.append(e)
            codes.append(c)
        return idx, np.concatenate(est), np.concatenate(codes), motion[idx][:, :3, 3]


def design(est: np.ndarray, codes: np.ndarray, pairs: int) -> np.ndarray:
    return np.concatenate([est, codes[:, :pairs].reshape(len(est), -1)], axis=1)


def fit(drives, pairs: int, lam: float):
    """Ridge regression of the residual on standardised [estimate | codes of pairs 1..pairs];
    returns the corrected estimator."""
    X = np.concatenate([design(e, c, pairs) for _, e, c, _ in drives])
    R = np.concatenate([y - e for _, e, _, y in drives])
    mu, sd = X.mean(0), X.std(0) + 1e-9
    Z = np.c_[(X - mu) / sd, np.ones(len(X))]
    reg = lam * np.eye(Z.shape[1])
    reg[-1, -1] = 0.0  # the intercept is not shrunk
    W = np.linalg.solve(Z.T @ Z + reg, Z.T @ R)

    def corrected(est: np.ndarray, codes: np.ndarray) -> np.ndarray:
        return est + np.c_[(design(est, codes, pairs) - mu) / sd, np.ones(len(est))] @ W

    return corrected


def frame_error(drives, estimator) -> float:
    e = np.concatenate([estimator(est, c) - y for _, est, c, y in drives])
    return float(np.linalg.norm(e, axis=1).mean())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("checkpoint", nargs="?", default=str(ROOT / "cnnslam/weights/cnn_t.pt"))
    ap.add_argument("--fit", nargs="+", default=["data/enc-val/*.images.npy"],
                    help="encoded drives the probe is fitted on (glob patterns)")  # fmt: skip
    ap.add_argument("--pairs", type=int, default=5, help="K: pairs (n, n-k), k = 1..K")
    ap.add_argument("--lambdas", type=float, nargs="+", default=[1e2, 1e3, 1e4, 1e5, 1e6])
    ap.add_argument("--folds", type=int, default=4)
    ap.add_argument("--sequences", nargs="+", default=list(TEST_SEQUENCES))
    ap.add_argument("--data", nargs="+", default=[str(ROOT / "data" / "sim")])
    ap.add_argument("--cache-dir", nargs="+", default=[str(ROOT / "data" / "cache")])
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    probe = Probe(args.checkpoint, args.pairs, args.threads)
    model = TranslationModel.load(args.checkpoint, threads=args.threads)
    paths = sorted({p for pattern in args.fit for p in glob.glob(pattern)})
    if not paths:
        raise SystemExit(
            f"--fit {' '.join(args.fit)}: no encoded drives (cnnslam dataset --encoded)"
        )
    seqs = [load_encoded(p, model.encoder()) for p in paths]
    drives = [probe.samples(s.images, s.motion) for s in seqs if len(s) > args.pairs]
    if len(drives) < args.folds:
        raise SystemExit(f"--fit: {len(drives)} drives longer than {args.pairs} frames, "
                         f"fewer than --folds {args.folds}")  # fmt: skip
    print(f"fitted on {len(drives)} drives, {sum(len(d[0]) for d in drives)} frames")
    folds = [drives[i :: args.folds] for i in range(args.folds)]
    estimators = {"network": lambda est, codes: est}
    print(f"frame error, m (network's own {frame_error(drives, estimators['network']):.4f}); "
          f"{args.folds}-fold cross-validated by lambda:")  # fmt: skip
    for pairs in sorted({probe.n, args.pairs}):
        cv = {}
        for lam in args.lambdas:
            errs = []
            for i in range(args.folds):
                rest = [d for j, f in enumerate(folds) if j != i for d in f]
                errs.append(frame_error(folds[i], fit(rest, pairs, lam)))
            cv[lam] = float(np.mean(errs))
        lam = min(cv, key=cv.get)
        estimators[f"pairs 1-{pairs}"] = fit(drives, pairs, lam)
        print(f"  pairs 1-{pairs}: " + ", ".join(f"{k:g} {v:.4f}" for k, v in cv.items()))
    rows, _ = logs(args)
    test = []
    for _, log, cache in rows:
        gt = ground_truth(log, None)
        images = encoded(log, model, cache, len(gt))
        motion = np.concatenate([np.eye(4)[None], np.linalg.inv(gt[:-1]) @ gt[1:]])
        # Frames 1..K-1 (fewer than K older frames) from the network as it streams a log.
        warm_up = np.array(stream(model, images[: args.pairs])[0]).reshape(-1, 3)
        test.append((gt, motion, warm_up, probe.samples(images, motion)))
    for name, estimator in estimators.items():
        results, cells = [], []
        for (label, _, _), (gt, motion, warm_up, (_, est, codes, _)) in zip(
            rows, test, strict=True
        ):
            t = np.concatenate([warm_up, estimator(est, codes)])
            k = kitti_odometry_error(gt, compose(list(t), motion[1:, :3, :3]))
            results.append(k)
            cells.append(f"{label} {k.t_err_pct:.2f}")
        p = kitti_pooled(results)
        print(f"{name:>12}: t_err % " + " / ".join(cells) + f"; pooled {p.t_err_pct:.2f} %")


if __name__ == "__main__":
    main()
