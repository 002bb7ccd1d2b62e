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
from cnnslam.lidar.encoded_set import is_complete
from cnnslam.simulation.log import gt_path_for, simulate_encoded, simulate_log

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
    "start_scan",
    "mount_tilt_deg",
    "drive_style",
    "climb_mps",
    "convoy",
    "hill_grade",
}
# What a chunk block passes on to each of its drives as it is.
_CHUNK_SHARED = (
    "split", "sensor", "moving_objects", "mount_tilt_deg", "drive_style", "climb_mps", "convoy",
    "hill_grade",
)  # fmt: skip
_CHUNK_KEYS = {"prefix", "trajectory", "seconds", "count", "chunk_scans", "every_scans",
               "first_scan", "worlds", "seed", *_CHUNK_SHARED}  # fmt: skip


def _expand_chunks(chunks: list, defaults: dict) -> list[dict]:
    """Short drives, each through its own seeded world: many places for training (see README).

    A chunk block with a trajectory cuts it into pieces of chunk_scans taken every every_scans
    from first_scan on (another first_scan: other pieces of the same trajectory); one with
    seconds makes count random drives. Worlds cycle through the given kinds.
    """
    out = []
    for k, raw in enumerate(chunks):
        c = {**{key: v for key, v in defaults.items() if key in _CHUNK_KEYS}, **raw}
        unknown = set(c) - _CHUNK_KEYS
        if unknown:
            raise SimulationError(
                f"dataset chunk block {k}: unknown keys {sorted(unknown)}; "
                f"valid: {sorted(_CHUNK_KEYS)}"
            )
        worlds = c.get("worlds") or ["urban"]
        worlds = [worlds] if isinstance(worlds, str) else list(worlds)
        prefix, seed0 = str(c.get("prefix", f"c{k}")), int(c.get("seed", 1000 * (k + 1)))
        base = {key: c[key] for key in _CHUNK_SHARED if key in c}
        if c.get("trajectory") is not None:
            from cnnslam.io.trajectory import read_kitti_poses

            n_poses = len(read_kitti_poses(c["trajectory"]))
            length, every = int(c.get("chunk_scans", 50)), int(c.get("every_scans", 250))
            first = int(c.get("first_scan", 0))
            if not 0 <= first < n_poses:
                raise SimulationError(
                    f"dataset chunk block {k}: first_scan {first} is not a scan of "
                    f"{c['trajectory']} ({n_poses} poses)"
                )
            starts = range(first, max(n_poses - length, first + 1), max(every, 1))
            extra = [{"trajectory": c["trajectory"], "start_scan": s, "max_scans": length}
                     for s in starts]  # fmt: skip
        else:
            extra = [{"seconds": float(c.get("seconds", 5.0))}] * int(c.get("count", 10))
        for i, e in enumerate(extra):
            out.append({**base, **e, "name": f"{prefix}-{i:03d}",
                        "world": worlds[i % len(worlds)], "seed": seed0 + i})  # fmt: skip
    return out


_SET_KEYS = {"prefix", "first_scan", "seed"}


def _repeat_per_set(chunks: list, sets: list | None) -> list:
    """The chunk blocks once per entry of `sets` (None: as they are). Each set names its drives
    (its prefix before the block's), where the pieces start (first_scan) and its seeds (its seed
    plus the block's), so that one config holds several sets of other pieces through other
    worlds."""
    if sets is None:
        return chunks
    if not isinstance(sets, list) or not sets:
        raise SimulationError("dataset config: 'sets' must be a non-empty list")
    out = []
    for k, s in enumerate(sets):
        if not isinstance(s, dict) or set(s) - _SET_KEYS or "prefix" not in s:
            raise SimulationError(
                f"dataset set {k}: {s!r}; a set has a prefix and may have first_scan and seed"
            )
        for c in chunks:
            block = {**c, "prefix": f"{s['prefix']}{c.get('prefix', '')}"}
            if "first_scan" in s:
                block["first_scan"] = s["first_scan"]
            block["seed"] = int(s.get("seed", 0)) + int(c.get("seed", 0))
            out.append(block)
    return out


def load_config(config: str | Path | dict) -> dict:
    """The dataset config as a dict: defaults + sequences, relative trajectories resolved."""
    base = Path.cwd()
    if not isinstance(config, dict):
        path = Path(config)
        if not path.is_file():
            raise SimulationError(f"dataset config {path} not found")
        config = yaml.safe_load(path.read_text()) or {}
        base = path.parent
    chunks = config.get("chunks") or []
    if not isinstance(chunks, list):
        raise SimulationError("dataset config: 'chunks' must be a list of blocks")
    chunks = _repeat_per_set(chunks, config.get("sets"))
    listed = config.get("sequences") or []
    if not isinstance(listed, list) or not (listed or chunks):
        raise SimulationError("dataset config needs a non-empty 'sequences' or 'chunks' list")
    defaults = dict(config.get("defaults") or {})
    root = Path(config.get("root", ".")).expanduser()
    root = root if root.is_absolute() else (base / root)

    def resolve(t):
        t = Path(str(t)).expanduser()
        return str(t if t.is_absolute() else (root / t).resolve())

    for c in chunks:
        if isinstance(c, dict) and c.get("trajectory") is not None:
            c["trajectory"] = resolve(c["trajectory"])
    seqs = []
    for k, raw in enumerate(list(listed) + _expand_chunks(chunks, defaults)):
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
            seq["trajectory"] = resolve(seq["trajectory"])
        seqs.append(seq)
    names = [s["name"] for s in seqs]
    if len(set(names)) != len(names):
        raise SimulationError(f"dataset config has repeated sequence names: {names}")
    return {"sequences": seqs}


def build_dataset(
    config: str | Path | dict[str, Any],
    out_dir: str | Path,
    progress: Callable[[int, int], None] | None = None,
    encoder=None,
    shard: tuple[int, int] = (0, 1),
    half: bool = False,
) -> dict:
    """Write out_dir/NN.mcap, NN.gt_kitti.txt per sequence and split.yaml; skips finished ones.

    With an encoder, each sequence goes straight to training matrices (NN.images.npy,
    NN.motion.npy, NN.json: simulate_encoded) instead of a log, as float16 with half. shard
    (i, n) builds every n-th sequence from the i-th, so n processes can share the work.
    """
    cfg = load_config(config)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    seqs = cfg["sequences"]
    done, built = [], []
    index, n_shards = shard
    for k, seq in enumerate(seqs):
        name = str(seq["name"])
        if k % n_shards != index:
            continue
        log_path = out / f"{name}.mcap"
        args = {key: v for key, v in seq.items() if key not in ("name", "split")}
        # The ground truth (or the .json) is written last: its presence marks a finished one.
        if encoder is not None:
            if is_complete(out / name):
                done.append(name)
            else:
                simulate_encoded(out / name, encoder, half=half, **args)
                built.append(name)
        elif log_path.is_file() and gt_path_for(log_path).is_file():
            log.info("%s: already complete, skipped", log_path)
            done.append(name)
        else:
            simulate_log(log_path, **args)
            built.append(name)
        if progress is not None:
            progress(k + 1, len(seqs))
    split = {s: [str(q["name"]) for q in seqs if q.get("split", "train") == s] for s in SPLITS}
    with atomic_write(out / "split.yaml") as f:
        yaml.safe_dump(split, f, sort_keys=False)
    return {"out_dir": str(out), "built": built, "skipped": done, "split": split}
