# SPDX-License-Identifier: MIT
"""The records that flow between modules: plain numpy arrays, no framework types."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class Scan:
    """One LiDAR sweep in the sensor frame (REP-103: x forward, y left, z up)."""

    stamp_ns: int  # header stamp of the sweep, int64 nanoseconds
    xyz: np.ndarray  # (N, 3) float32, metres
    intensity: np.ndarray  # (N,) float32, KITTI scale 0..1
    ring: np.ndarray | None = None  # (N,) int16 laser index, 0 = lowest beam; None if unknown
    point_time: np.ndarray | None = None  # (N,) float32 seconds relative to stamp_ns
    frame_id: str = "lidar"

    def __len__(self) -> int:
        return int(self.xyz.shape[0])

    def select(self, mask: np.ndarray) -> Scan:
        """The scan restricted to the points where mask is true, every array kept aligned."""
        return Scan(
            stamp_ns=self.stamp_ns,
            xyz=self.xyz[mask],
            intensity=self.intensity[mask],
            ring=None if self.ring is None else self.ring[mask],
            point_time=None if self.point_time is None else self.point_time[mask],
            frame_id=self.frame_id,
        )


@dataclass
class ImuSamples:
    """IMU measurements in the IMU frame, time ordered."""

    stamp_ns: np.ndarray  # (M,) int64 nanoseconds
    gyro: np.ndarray  # (M, 3) float64 rad/s
    accel: np.ndarray  # (M, 3) float64 m/s^2 (specific force, gravity included)
    frame_id: str = "imu"
    orientation: np.ndarray | None = None  # (M, 4) quaternion x, y, z, w when the device gives one

    def __len__(self) -> int:
        return int(self.stamp_ns.shape[0])


@dataclass
class GroundTruth:
    """Reference poses: T[k] maps points of the LiDAR frame at stamp_ns[k] into the world."""

    stamp_ns: np.ndarray  # (K,) int64 nanoseconds
    T: np.ndarray  # (K, 4, 4) float64

    def __len__(self) -> int:
        return int(self.stamp_ns.shape[0])
