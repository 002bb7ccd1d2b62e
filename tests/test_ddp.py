# SPDX-License-Identifier: MIT
"""Training under torchrun with two CPU processes (gloo): both ranks end with the same weights."""

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

SCRIPT = textwrap.dedent(
    """
    import json, os, sys
    from cnnslam.training import train
    out = sys.argv[1]
    cfg = {
        "network": {"kind": "t", "channels": [4, 8], "hidden": 8, "dropout": 0.0},
        "data": {"synthetic": {"train_sequences": 2, "val_sequences": 1, "frames": 10,
                               "n_rings": 16}},
        "optim": {"epochs": 2, "batch_size": 4, "max_steps_per_epoch": 3},
        "output": {"dir": os.path.join(out, "run")},
        "threads": 1,
    }
    s = train(cfg)
    with open(os.path.join(out, f"rank{s['rank']}.json"), "w") as f:
        json.dump({"sha": s["weights_sha256"], "world": s["world_size"]}, f)
    """
)


def test_two_ranks_end_with_identical_weights(tmp_path):
    script = tmp_path / "job.py"
    script.write_text(SCRIPT)
    env = {**os.environ, "OMP_NUM_THREADS": "1", "PYTHONPATH": str(ROOT)}
    cmd = [sys.executable, "-m", "torch.distributed.run", "--standalone", "--nproc_per_node=2",
           str(script), str(tmp_path)]  # fmt: skip
    r = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=180)
    # the ranks' own output comes before torchrun's summary of the failure
    assert r.returncode == 0, r.stderr[-8000:]
    ranks = [json.loads((tmp_path / f"rank{i}.json").read_text()) for i in (0, 1)]
    assert ranks[0]["world"] == ranks[1]["world"] == 2
    assert ranks[0]["sha"] == ranks[1]["sha"]
    files = sorted(p.name for p in (tmp_path / "run").iterdir())
    assert "last.pt" in files and "losses.csv" in files  # written once, by rank 0
