# SPDX-License-Identifier: MIT
"""KITTI odometry sequences and raw drives -> MCAP logs any ROS 2 tool can read."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from cnnslam.errors import KittiError
from cnnslam.io.kitti import KittiOdometryReader, KittiRawReader
from cnnslam.io.mcap import McapWriter

LIDAR_TOPIC, IMU_TOPIC, GT_TOPIC = "/velodyne_points", "/imu/data", "/ground_truth"


def convert_kitti(
    seq_dir: str | Path,
    out_path: str | Path,
    poses_path: str | Path | None = None,
    progress: Callable[[int, int], None] | None = None,
    compression: str = "zstd",
) -> Path:
    """Write a KITTI sequence (or raw drive) as MCAP: PointCloud2 with ring, Imu, LiDAR-frame GT."""
    seq_dir = Path(seq_dir)
    if (seq_dir / "velodyne_points" / "data").is_dir():
        if poses_path is not None:
            raise KittiError(
                f"{seq_dir}: a raw drive takes its ground truth from oxts/, not {poses_path}"
            )
        reader: KittiOdometryReader | KittiRawReader = KittiRawReader(seq_dir)
    else:
        reader = KittiOdometryReader(seq_dir, poses_path)
    imu, gt = reader.imu(), reader.ground_truth()
    total = len(reader)
    with McapWriter(out_path, compression=compression) as w:
        if imu is not None:
            w.write_imu(imu.stamp_ns, imu.gyro, imu.accel, topic=IMU_TOPIC, frame_id=imu.frame_id)
        if gt is not None:
            w.write_pose(
                gt.stamp_ns, gt.T, topic=GT_TOPIC, frame_id="world", child_frame_id="velodyne"
            )
        for n, scan in enumerate(reader, start=1):
            w.write_scan(scan, topic=LIDAR_TOPIC, frame_id="velodyne")
            if progress is not None:
                progress(n, total)
    return Path(out_path)
