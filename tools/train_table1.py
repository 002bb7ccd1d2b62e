# SPDX-License-Identifier: MIT
"""Train the networks of Table I (N = 1, 2, 3, 5, 7) under one wall-time budget each.

    .venv/bin/python tools/train_table1.py [--minutes 5] [--n 1 2 3 5 7] [--kind t R Rt]

Each network is recipes/cnn_t/05_n2_head.yaml with its kind and N set: the CNN part of the N = 1
CNN-t (step 04 of the cnn_t recipe), a fresh head, then the same wall time on the same drives.
Output runs/table1-nN/last.pt (CNN-t), runs/table1-R-nN, runs/table1-Rt-nN; the benchmark reads
them with --checkpoints 1=runs/table1-n1/last.pt 2=..., --checkpoints-r ..., --checkpoints-rt ...
One run at a time: the budget is wall time.
"""

from __future__ import annotations

import argparse
import copy
import logging

from cnnslam.config import read_yaml_mapping
from cnnslam.training import train

RECIPE = "recipes/cnn_t/05_n2_head.yaml"
EPOCHS = 1000  # a run ends when its budget is spent


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--minutes", type=float, default=5.0, help="wall budget per network")
    ap.add_argument("--n", type=int, nargs="+", default=[1, 2, 3, 5, 7])
    ap.add_argument("--kind", nargs="+", default=["t"], choices=["t", "R", "Rt"])
    ap.add_argument("--recipe", default=RECIPE)
    args = ap.parse_args()
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(message)s")
    base = read_yaml_mapping(args.recipe, "training config")
    rows: dict[str, dict] = {}
    for kind in args.kind:
        for n in args.n:
            cfg = copy.deepcopy(base)
            cfg["network"].update(kind=kind, n_previous=n)
            cfg["optim"].update(epochs=EPOCHS, max_minutes=args.minutes)
            tag = "" if kind == "t" else f"-{kind}"
            cfg["output"] = {"dir": f"runs/table1{tag}-n{n}"}
            s = train(cfg)
            last = s["history"][-1]
            rows.setdefault(kind, {})[n] = s["last"]
            errs = ", ".join(f"{k} {v:.3f}" for k, v in last.items() if k.startswith("val_"))
            steps = cfg["optim"]["max_steps_per_epoch"]
            print(f"CNN-{kind} N={n}: {s['epochs']} x {steps} batches, {errs} -> {s['last']}")
    flags = {"t": "--checkpoints", "R": "--checkpoints-r", "Rt": "--checkpoints-rt"}
    for kind, paths in rows.items():
        print(flags[kind], " ".join(f"{n}={p}" for n, p in paths.items()))


if __name__ == "__main__":
    main()
