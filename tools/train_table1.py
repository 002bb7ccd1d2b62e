# SPDX-License-Identifier: MIT
"""Train the CNN-t networks of Table I (N = 1, 2, 3, 5, 7) under one wall-time budget each.

    .venv/bin/python tools/train_table1.py [--minutes 5] [--n 1 2 3 5 7]

Recipe: configs/train/table1.yaml, output runs/table1-nN/last.pt; the benchmark reads them with
--checkpoints 1=runs/table1-n1/last.pt 2=... One run at a time: the budget is wall time.
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from cnnslam.config import read_yaml_mapping  # noqa: E402
from cnnslam.training import train  # noqa: E402

RECIPE = "configs/train/table1.yaml"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--minutes", type=float, default=5.0, help="wall budget per network")
    ap.add_argument("--n", type=int, nargs="+", default=[1, 2, 3, 5, 7])
    ap.add_argument("--recipe", default=RECIPE)
    args = ap.parse_args()
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(message)s")
    base = read_yaml_mapping(args.recipe, "training config")
    rows = {}
    for n in args.n:
        cfg = json.loads(json.dumps(base))  # a deep copy
        cfg["network"]["n_previous"] = n
        cfg["optim"]["max_minutes"] = args.minutes
        cfg["output"]["dir"] = f"{base['output']['dir']}-n{n}"
        s = train(cfg)
        last = s["history"][-1]
        rows[n] = {"checkpoint": s["last"], "epochs": s["epochs"], **last}
        err = last.get("val_t_err_m", float("nan"))
        steps = cfg["optim"]["max_steps_per_epoch"]
        print(f"N={n}: {s['epochs']} x {steps} batches, val_t_err_m {err:.3f} -> {s['last']}")
    print(" ".join(f"{n}={r['checkpoint']}" for n, r in rows.items()))


if __name__ == "__main__":
    main()
