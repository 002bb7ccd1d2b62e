# SPDX-License-Identifier: MIT
"""Choose the reader of a log from its path, by an explicit table of formats."""

from __future__ import annotations

import logging
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Protocol

from cnnslam.errors import InputError
from cnnslam.types import GroundTruth, ImuSamples, Scan

log = logging.getLogger(__name__)


class LogReader(Protocol):
    """What every reader offers: time-ordered Scans, and IMU and ground truth when present."""

    path: Path

    def __iter__(self) -> Iterator[Scan]: ...
    def __len__(self) -> int: ...
    def imu(self) -> ImuSamples | None: ...
    def ground_truth(self) -> GroundTruth | None: ...


def _mcap(path: Path, **topics: str | None) -> LogReader:
    from cnnslam.io.mcap import McapReader

    return McapReader(path, **topics)


def _no_topics(path: Path, topics: dict[str, str | None]) -> None:
    given = [k for k, v in topics.items() if v is not None]
    if given:
        log.warning("%s: a KITTI folder has no topics; ignoring %s", path, ", ".join(given))


def _kitti_odometry(path: Path, **topics: str | None) -> LogReader:
    from cnnslam.io.kitti import KittiOdometryReader

    _no_topics(path, topics)
    return KittiOdometryReader(path)


def _kitti_raw(path: Path, **topics: str | None) -> LogReader:
    from cnnslam.io.kitti import KittiRawReader

    _no_topics(path, topics)
    return KittiRawReader(path)


# name -> (recognises the path, opens it, what the user should give)
READERS: dict[str, tuple[Callable[[Path], bool], Callable[..., LogReader], str]] = {
    "mcap": (lambda p: p.is_file() and p.suffix == ".mcap", _mcap, "a .mcap file"),
    "rosbag2": (
        lambda p: (p / "metadata.yaml").is_file(),
        _mcap,
        "a rosbag2 folder (metadata.yaml + .mcap files)",
    ),
    "kitti-odometry": (
        lambda p: (p / "velodyne").is_dir() and (p / "times.txt").is_file(),
        _kitti_odometry,
        "a KITTI odometry sequence (velodyne/ and times.txt)",
    ),
    "kitti-raw": (
        lambda p: (p / "velodyne_points" / "data").is_dir(),
        _kitti_raw,
        "a KITTI raw drive (velodyne_points/data)",
    ),
}


def log_format(path: str | Path) -> str:
    """The READERS key that recognises the path."""
    path = Path(path)
    for name, (matches, _, _) in READERS.items():
        if matches(path):
            return name
    expected = "; ".join(what for _, _, what in READERS.values())
    found = "no such path" if not path.exists() else ("a folder" if path.is_dir() else "a file")
    raise InputError(f"{path}: not a log we can read (found {found}); expected {expected}")


def open_log(
    path: str | Path,
    lidar_topic: str | None = None,
    imu_topic: str | None = None,
    gt_topic: str | None = None,
) -> LogReader:
    """The reader for an MCAP file, rosbag2 folder, KITTI odometry sequence or raw drive."""
    path = Path(path)
    _, open_reader, _ = READERS[log_format(path)]
    return open_reader(path, lidar_topic=lidar_topic, imu_topic=imu_topic, gt_topic=gt_topic)
