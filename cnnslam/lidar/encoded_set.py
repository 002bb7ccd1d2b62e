# SPDX-License-Identifier: MIT
"""The files of an encoded drive: STEM.images.npy (frames [F, 3, rings, cols], float32 or
float16), STEM.motion.npy (F, 4, 4; the motion of each frame in the one before, row 0 the
identity) and STEM.json (its metadata; "encoder" holds the encoder settings). The simulator
writes them (`cnnslam dataset --encoded`), the trainer reads them; numpy only, no torch.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from cnnslam.errors import InputError

ENCODED_SUFFIX = ".images.npy"


def encoded_files(path: str | Path) -> tuple[Path, Path, Path]:
    """STEM.images.npy, STEM.motion.npy and STEM.json of an encoded drive, from its stem or its
    images file."""
    p = Path(path)
    stem = p.name[: -len(ENCODED_SUFFIX)] if p.name.endswith(ENCODED_SUFFIX) else p.name
    images, motion, meta = (p.with_name(stem + e) for e in (ENCODED_SUFFIX, ".motion.npy", ".json"))
    return images, motion, meta


def is_complete(stem: str | Path) -> bool:
    """Whether a drive was written to the end (its .json goes last)."""
    return encoded_files(stem)[2].is_file()


def save_npy(path: Path, a: np.ndarray) -> None:
    """np.save through a temporary file, so a reader never meets a half-written array."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp.npy")
    np.save(tmp, a)
    os.replace(tmp, path)


def save_encoded(stem: str | Path, images: np.ndarray, motion: np.ndarray, meta: dict) -> None:
    """Write an encoded drive; meta must hold "encoder" (its settings). The .json goes last:
    its presence marks the drive complete."""
    if "encoder" not in meta:
        raise ValueError("the metadata of an encoded drive must hold its encoder settings")
    img_path, mot_path, meta_path = encoded_files(stem)
    save_npy(img_path, images)
    save_npy(mot_path, motion)
    tmp = meta_path.with_name(f".{meta_path.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(meta, indent=1))
    os.replace(tmp, meta_path)


def encoded_settings(path: str | Path) -> dict:
    """The encoder settings of an encoded drive (its STEM.json)."""
    meta = encoded_files(path)[2]
    try:
        return dict(json.loads(meta.read_text())["encoder"])
    except (OSError, ValueError, KeyError, TypeError) as e:
        raise InputError(f"{meta}: no encoder settings of {Path(path).name} ({e})") from None


def read_encoded(path: str | Path) -> tuple[np.ndarray, np.ndarray, dict]:
    """(frames memory-mapped, motions, encoder settings) of an encoded drive; InputError if
    they do not fit together."""
    img_path, mot_path, _ = encoded_files(path)
    settings = encoded_settings(img_path)
    images = np.load(img_path, mmap_mode="r")
    motion = np.load(mot_path)
    if images.ndim != 4 or images.shape[0] != motion.shape[0] or motion.shape[1:] != (4, 4):
        raise InputError(
            f"{img_path}: images {images.shape} and motions {motion.shape} do not match "
            "[F, 3, rings, cols] and [F, 4, 4]"
        )
    return images, motion, settings
