# SPDX-License-Identifier: MIT
"""build_dataset: a KITTI-like suite of simulated sequences from a YAML config, resumable."""

from __future__ import annotations

import logging
from collections.abc import Callable
from pathlib import Path
from typing import Any

import yaml

from cnnslam.errors import SimulationError
from cnnslam.io.atomic import atomic_write
from cnnslam.simulation.log import gt_path_for, simulate_log

log = logging.getLogger(__name__)

SPLITS = ("train", "val", "test")
_SEQ_KEYS = {
    "name",
    "split",
    "world",
    "sensor",
    "imu_grade",
    "seconds",
    "trajectory",
    "seed",
    "max_scans",
    "moving_objects",
}


def load_config(config: str | Path | dict) -> dict:
    """The dataset config as a dict: defaults + sequences, relative trajectories resolved."""
    base = Path.cwd()
    if not isinstance(config, dict):
        path = Path(config)
        if not path.is_file():
            raise SimulationError(f"dataset config {path} not found")
        config = yaml.safe_load(path.read_text()) or {}
        base = path.parent
    if not isinstance(config.get("sequences"), list) or not config["sequences"]:
        raise SimulationError("dataset config needs a non-empty 'sequences' list")
    defaults = dict(config.get("defaults") or {})
    root = Path(config.get("root", ".")).expanduser()
    root = root if root.is_absolute() else (base / root)
    seqs = []
    for k, raw in enumerate(config["sequences"]):
        seq = {**defaults, **raw}
        unknown = set(seq) - _SEQ_KEYS
        if unknown:
            raise SimulationError(
                f"dataset sequence {k}: unknown keys {sorted(unknown)}; valid: {sorted(_SEQ_KEYS)}"
            )
        seq.setdefault("name", f"{k:02d}")
        if seq.get("split", "train") not in SPLITS:
            raise SimulationError(f"sequence {seq['name']}: split must be one of {SPLITS}")
        if seq.get("trajectory") is not None:
            t = Path(str(seq["trajectory"])).expanduser()
            seq["trajectory"] = str(t if t.is_absolute() else (root / t).resolve())
        seqs.append(seq)
    names = [s["name"] for s in seqs]
    if len(set(names)) != len(names):
        raise SimulationError(f"dataset config has repeated sequence names: {names}")
    return {"sequences": seqs}


def build_dataset(
    config: str | Path | dict[str, Any],
    out_dir: str | Path,
    progress: Callable[[int, int], None] | None = None,
) -> dict:
    """Write out_dir/NN.mcap, NN.gt_kitti.txt per sequence and split.yaml; skips finished ones."""
    cfg = load_config(config)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    seqs = cfg["sequences"]
    done, built = [], []
    for k, seq in enumerate(seqs):
        name = str(seq["name"])
        log_path = out / f"{name}.mcap"
        # The ground truth is written after the log is moved into place: both present = complete.
        if log_path.is_file() and gt_path_for(log_path).is_file():
            log.info("%s: already complete, skipped", log_path)
            done.append(name)
        else:
            args = {key: v for key, v in seq.items() if key not in ("name", "split")}
            simulate_log(log_path, **args)
            built.append(name)
        if progress is not None:
            progress(k + 1, len(seqs))
    split = {s: [str(q["name"]) for q in seqs if q.get("split", "train") == s] for s in SPLITS}
    with atomic_write(out / "split.yaml") as f:
        yaml.safe_dump(split, f, sort_keys=False)
    return {"out_dir": str(out), "built": built, "skipped": done, "split": split}
