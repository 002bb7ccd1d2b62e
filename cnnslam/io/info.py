# SPDX-License-Identifier: MIT
"""What a log holds (topics, counts, rates, cloud fields), shown like `ros2 bag info`."""

from __future__ import annotations

import datetime as dt
from pathlib import Path
from typing import Any

import numpy as np

from cnnslam.errors import InputError
from cnnslam.io.registry import log_format, open_log

_TYPE_NAMES = {
    1: "INT8",
    2: "UINT8",
    3: "INT16",
    4: "UINT16",
    5: "INT32",
    6: "UINT32",
    7: "FLOAT32",
    8: "FLOAT64",
}


def _rate_hz(count: int, first: int | None, last: int | None) -> float | None:
    if count < 2 or first is None or last is None or last <= first:
        return None
    return (count - 1) / ((last - first) * 1e-9)


def _topic(topic: str, type_: str, count: int, first: int | None, last: int | None) -> dict:
    return {
        "topic": topic,
        "type": type_,
        "count": count,
        "first_ns": first,
        "last_ns": last,
        "rate_hz": _rate_hz(count, first, last),
    }


def _size_bytes(path: Path) -> int:
    if path.is_file():
        return path.stat().st_size
    return sum(p.stat().st_size for p in path.rglob("*") if p.is_file())


def _points_stats(counts: list[int]) -> dict | None:
    if not counts:
        return None
    return {
        "min": int(min(counts)),
        "mean": float(np.mean(counts)),
        "max": int(max(counts)),
        "sampled": len(counts),
    }


def _mcap_info(reader: Any, sample: int) -> dict:
    from cnnslam.io.pointcloud2 import decode_pointcloud2

    topics = [_topic(t.topic, t.type, t.count, t.first_ns, t.last_ns) for t in reader.summary()]
    fields, counts = [], []
    for msg in reader.raw_messages(reader.lidar_topic, limit=sample):
        if not fields:
            fields = [
                {
                    "name": f.name,
                    "offset": int(f.offset),
                    "datatype": _TYPE_NAMES.get(int(f.datatype), str(f.datatype)),
                    "count": int(f.count),
                }
                for f in msg.fields
            ]
        counts.append(len(decode_pointcloud2(msg)))
    return {
        "format": "mcap",
        "topics": topics,
        "lidar_fields": fields,
        "points_per_scan": _points_stats(counts),
        "truncated": reader.truncated,
        "files": [str(p) for p in reader.files],
    }


def _kitti_info(reader: Any, fmt: str) -> dict:
    stamps = reader.stamps_ns[np.asarray(reader.frame_indices, dtype=np.int64)]
    first, last = (int(stamps[0]), int(stamps[-1])) if len(stamps) else (None, None)
    topics = [_topic("velodyne", "kitti/velodyne.bin", len(stamps), first, last)]
    imu = reader.imu()
    if imu is not None:
        topics.append(
            _topic("oxts", "kitti/oxts", len(imu), int(imu.stamp_ns[0]), int(imu.stamp_ns[-1]))
        )
    gt = reader.ground_truth()
    if gt is not None:
        topics.append(
            _topic(
                "ground_truth", "kitti/poses", len(gt), int(gt.stamp_ns[0]), int(gt.stamp_ns[-1])
            )
        )
    fields = [
        {"name": n, "offset": 4 * k, "datatype": "FLOAT32", "count": 1}
        for k, n in enumerate(("x", "y", "z", "reflectance"))
    ]
    # Every .bin holds 16 bytes a point: the sizes give the exact counts without reading.
    counts = [p.stat().st_size // 16 for p in reader.scan_paths]
    return {
        "format": fmt,
        "topics": topics,
        "lidar_fields": fields,
        "points_per_scan": _points_stats(counts),
        "truncated": False,
        "files": [str(reader.path)],
    }


def log_info(path: str | Path, sample: int = 20, **topics: str | None) -> dict:
    """Topics, counts, duration, rates, LiDAR fields and points per scan (first `sample` scans)."""
    path = Path(path)
    if not path.exists():  # the words `cnnslam map` uses for the same mistake
        raise InputError(f"{path}: log not found")
    fmt = log_format(path)
    reader = open_log(path, **topics)
    info = _mcap_info(reader, sample) if fmt in ("mcap", "rosbag2") else _kitti_info(reader, fmt)
    firsts = [t["first_ns"] for t in info["topics"] if t["first_ns"] is not None]
    lasts = [t["last_ns"] for t in info["topics"] if t["last_ns"] is not None]
    info.update(
        path=str(path),
        size_bytes=_size_bytes(path),
        start_ns=min(firsts, default=None),
        end_ns=max(lasts, default=None),
        duration_s=(max(lasts) - min(firsts)) * 1e-9 if firsts else 0.0,
        messages=sum(t["count"] for t in info["topics"]),
    )
    names = {t["topic"] for t in info["topics"]}
    info["lidar_topic"] = getattr(reader, "lidar_topic", "velodyne")
    info["imu_topic"] = getattr(reader, "imu_topic", "oxts" if "oxts" in names else None)
    info["gt_topic"] = getattr(
        reader, "gt_topic", "ground_truth" if "ground_truth" in names else None
    )
    return info


def _size(n: int) -> str:
    for unit in ("B", "KiB", "MiB", "GiB"):
        if n < 1024 or unit == "GiB":
            return f"{n:.1f} {unit}" if unit != "B" else f"{n} B"
        n /= 1024
    return f"{n} B"


def _stamp(ns: int | None) -> str:
    """A stamp in ns as ISO-8601 UTC, to the microsecond (datetime's resolution)."""
    if ns is None:
        return "-"
    t = dt.datetime(1970, 1, 1, tzinfo=dt.timezone.utc) + dt.timedelta(microseconds=ns // 1000)
    return t.isoformat(timespec="microseconds").replace("+00:00", "Z")


def format_info(info: dict) -> str:
    """The info dict as text laid out like `ros2 bag info`."""
    pad = 19
    lines = [
        f"{'Files:':<{pad}}{info['files'][0]}",
        *[f"{'':<{pad}}{f}" for f in info["files"][1:]],
        f"{'Bag size:':<{pad}}{_size(info['size_bytes'])}",
        f"{'Storage id:':<{pad}}{info['format']}" + ("  (TRUNCATED)" if info["truncated"] else ""),
        f"{'Duration:':<{pad}}{info['duration_s']:.3f} s",
        f"{'Start:':<{pad}}{_stamp(info['start_ns'])}",
        f"{'End:':<{pad}}{_stamp(info['end_ns'])}",
        f"{'Messages:':<{pad}}{info['messages']}",
    ]
    width = max((len(t["topic"]) for t in info["topics"]), default=0)
    tw = max((len(t["type"]) for t in info["topics"]), default=0)
    for k, t in enumerate(info["topics"]):
        rate = "-" if t["rate_hz"] is None else f"{t['rate_hz']:.2f} Hz"
        head = "Topic information: " if k == 0 else " " * pad
        lines.append(
            f"{head}Topic: {t['topic']:<{width}} | Type: {t['type']:<{tw}} | "
            f"Count: {t['count']} | Rate: {rate}"
        )
    lines.append(f"{'LiDAR topic:':<{pad}}{info['lidar_topic']}")
    lines.append(f"{'IMU topic:':<{pad}}{info['imu_topic'] or '-'}")
    lines.append(f"{'Ground truth:':<{pad}}{info['gt_topic'] or '-'}")
    fields = ", ".join(
        f"{f['name']}:{f['datatype']}@{f['offset']}" + (f"x{f['count']}" if f["count"] > 1 else "")
        for f in info["lidar_fields"]
    )
    lines.append(f"{'Point fields:':<{pad}}{fields or '-'}")
    pps = info["points_per_scan"]
    if pps:
        lines.append(
            f"{'Points per scan:':<{pad}}min {pps['min']} / mean {pps['mean']:.0f} / "
            f"max {pps['max']} ({pps['sampled']} scans)"
        )
    return "\n".join(lines)
