# SPDX-License-Identifier: MIT
"""Shared fixtures: the real KITTI reference data (skipped when absent), PointCloud2 builders and
a stand-in CNN-t."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

KITTI_DIR = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "kitti_odometry"


@pytest.fixture(scope="module")
def kitti_dir() -> Path:
    """The shared KITTI odometry folder (poses/, sequences/00 with two scans)."""
    if not (KITTI_DIR / "sequences" / "00" / "velodyne" / "000000.bin").is_file():
        pytest.skip(f"shared KITTI data absent: {KITTI_DIR}")
    return KITTI_DIR


@pytest.fixture(scope="module")
def kitti_seq00(kitti_dir: Path) -> Path:
    return kitti_dir / "sequences" / "00"


def pc2_msg(
    fields: list[tuple[str, int, int]],
    data: bytes,
    width: int,
    point_step: int,
    height: int = 1,
    row_step: int | None = None,
    bigendian: bool = False,
    stamp_ns: int = 1_500_000_000_123_456_789,
    frame_id: str = "lidar",
    counts: dict[str, int] | None = None,
) -> SimpleNamespace:
    """A PointCloud2 shaped like mcap_ros2's decoded message; fields are (name, offset, type)."""
    sec, nanosec = divmod(stamp_ns, 1_000_000_000)
    counts = counts or {}
    return SimpleNamespace(
        header=SimpleNamespace(stamp=SimpleNamespace(sec=sec, nanosec=nanosec), frame_id=frame_id),
        height=height,
        width=width,
        fields=[
            SimpleNamespace(name=n, offset=o, datatype=t, count=counts.get(n, 1))
            for n, o, t in fields
        ],
        is_bigendian=bigendian,
        point_step=point_step,
        row_step=width * point_step if row_step is None else row_step,
        data=data,
        is_dense=False,
    )


def structured_bytes(layout: list[tuple[str, int, str]], itemsize: int, columns: dict) -> bytes:
    """Pack columns into records of `itemsize` bytes with fields at the given offsets/dtypes."""
    dtype = np.dtype(
        {
            "names": [n for n, _, _ in layout],
            "offsets": [o for _, o, _ in layout],
            "formats": [f for _, _, f in layout],
            "itemsize": itemsize,
        }
    )
    n = len(next(iter(columns.values())))
    arr = np.zeros(n, dtype=dtype)
    for name, values in columns.items():
        arr[name] = values
    return arr.tobytes()


class StepCnn:
    """A stand-in CNN-t that reads every step as 1 m forward with a 2 cm sigma."""

    n_previous = 1

    def __init__(self) -> None:
        self.pushed = 0

    def encoder(self):
        from cnnslam.lidar.encoding import Encoder

        return Encoder(n_rings=4)

    def push(self, image):
        self.pushed += 1
        return None if self.pushed == 1 else (np.array([1.0, 0.0, 0.0]), np.eye(3) * 0.02**2)
