# SPDX-License-Identifier: MIT
"""KITTI (12 floats a line, row-major 3x4) and TUM (t x y z qx qy qz qw) trajectory files."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cnnslam.errors import TrajectoryError
from cnnslam.geometry import matrix_to_quat, quat_to_matrix
from cnnslam.io.atomic import atomic_write


def _read_rows(path: Path, width: int, kind: str) -> np.ndarray:
    if not path.is_file():
        raise TrajectoryError(f"{path}: trajectory file not found")
    rows = []
    for n, line in enumerate(path.read_text().splitlines(), start=1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        parts = line.replace(",", " ").split()
        if len(parts) != width:
            raise TrajectoryError(
                f"{path}:{n}: expected {width} numbers a line ({kind}), found {len(parts)}"
            )
        try:
            rows.append([float(p) for p in parts])
        except ValueError:
            raise TrajectoryError(f"{path}:{n}: not a number in {line[:60]!r}") from None
    if not rows:
        raise TrajectoryError(f"{path}: no poses in the file")
    data = np.asarray(rows, dtype=np.float64)
    if not np.all(np.isfinite(data)):
        raise TrajectoryError(f"{path}: NaN or Inf in the poses")
    return data


def read_kitti_poses(path: str | Path) -> np.ndarray:
    """Poses (K, 4, 4) from a KITTI file."""
    data = _read_rows(Path(path), 12, "KITTI: row-major 3x4 matrix")
    T = np.tile(np.eye(4), (len(data), 1, 1))
    T[:, :3, :4] = data.reshape(-1, 3, 4)
    return T


def write_kitti_poses(path: str | Path, T: np.ndarray) -> None:
    """Write poses (K, 4, 4) as a KITTI file, atomically."""
    T = np.asarray(T, dtype=np.float64)
    with atomic_write(path) as f:
        np.savetxt(f, T[:, :3, :4].reshape(len(T), 12), fmt="%.9e")


def read_tum(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """(stamps_s (K,), poses (K, 4, 4)) from a TUM file."""
    data = _read_rows(Path(path), 8, "TUM: t x y z qx qy qz qw")
    T = np.tile(np.eye(4), (len(data), 1, 1))
    T[:, :3, :3] = quat_to_matrix(data[:, 4:8])
    T[:, :3, 3] = data[:, 1:4]
    return data[:, 0], T


def write_tum(path: str | Path, stamps_ns: np.ndarray, T: np.ndarray) -> None:
    """Write poses (K, 4, 4) with int64 ns stamps as a TUM file, atomically."""
    T = np.asarray(T, dtype=np.float64)
    stamps_ns = np.asarray(stamps_ns, dtype=np.int64)
    if len(stamps_ns) != len(T):
        raise TrajectoryError(f"{path}: {len(stamps_ns)} stamps for {len(T)} poses")
    q = matrix_to_quat(T[:, :3, :3]) if len(T) else np.zeros((0, 4))
    with atomic_write(path) as f:
        for s, t, qq in zip(stamps_ns, T[:, :3, 3], q, strict=True):
            sec, ns = divmod(int(s), 1_000_000_000)
            f.write(f"{sec}.{ns:09d} {t[0]:.9f} {t[1]:.9f} {t[2]:.9f} ")
            f.write(f"{qq[0]:.9f} {qq[1]:.9f} {qq[2]:.9f} {qq[3]:.9f}\n")
