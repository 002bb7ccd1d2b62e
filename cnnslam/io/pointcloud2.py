# SPDX-License-Identifier: MIT
"""sensor_msgs/PointCloud2 <-> Scan with numpy only: any field layout, endianness and padding.

Intensity scale: Scan carries KITTI reflectance 0..1. A cloud whose intensity (or Ouster
`reflectivity`) exceeds 1 is taken to be on the 0..255 scale of the Velodyne and most ROS
drivers and divided by 255; beyond 255 it is taken as 16-bit (divided by 65535, clipped to 1).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from cnnslam.errors import PointCloudError
from cnnslam.types import Scan

# sensor_msgs/PointField datatype constants -> numpy kind and size.
DATATYPES: dict[int, str] = {1: "i1", 2: "u1", 3: "i2", 4: "u2", 5: "i4", 6: "u4", 7: "f4", 8: "f8"}
INT8, UINT8, INT16, UINT16, INT32, UINT32, FLOAT32, FLOAT64 = range(1, 9)

INTENSITY_NAMES = ("intensity", "reflectivity")
RING_NAMES = ("ring", "channel")
# Per-point time above this many seconds is an absolute epoch stamp, not an offset in the sweep.
_ABSOLUTE_TIME_S = 1e8
_ABSOLUTE_TIME_NS = 1e15  # and above this, absolute nanoseconds


def _get(obj: Any, name: str) -> Any:
    """Attribute of a decoded message, or key of a dict message."""
    return obj[name] if isinstance(obj, dict) else getattr(obj, name)


def header_stamp_ns(msg: Any) -> int:
    """The header stamp of a ROS 2 message in int64 nanoseconds."""
    stamp = _get(_get(msg, "header"), "stamp")
    return int(_get(stamp, "sec")) * 1_000_000_000 + int(_get(stamp, "nanosec"))


def cloud_dtype(fields: list[Any], point_step: int, bigendian: bool) -> np.dtype:
    """The structured numpy dtype of one point, built from the PointField list."""
    order = ">" if bigendian else "<"
    names, formats, offsets = [], [], []
    for f in fields:
        name, offset = str(_get(f, "name")), int(_get(f, "offset"))
        datatype, count = int(_get(f, "datatype")), max(int(_get(f, "count")), 1)
        if datatype not in DATATYPES:
            raise PointCloudError(
                f"PointCloud2 field {name!r}: unknown datatype {datatype}, expected 1..8 "
                "(INT8..FLOAT64)"
            )
        size = np.dtype(DATATYPES[datatype]).itemsize * count
        if offset < 0 or offset + size > point_step:
            raise PointCloudError(
                f"PointCloud2 field {name!r}: bytes {offset}..{offset + size} lie outside "
                f"point_step {point_step}"
            )
        if name in names or not name:
            continue  # a repeated or unnamed field is padding for our purposes
        names.append(name)
        formats.append(
            (order + DATATYPES[datatype], (count,)) if count > 1 else order + DATATYPES[datatype]
        )
        offsets.append(offset)
    return np.dtype(
        {"names": names, "formats": formats, "offsets": offsets, "itemsize": point_step}
    )


def _points(msg: Any) -> np.ndarray:
    """The cloud as a flat structured array (row padding removed)."""
    height, width = int(_get(msg, "height")), int(_get(msg, "width"))
    point_step, row_step = int(_get(msg, "point_step")), int(_get(msg, "row_step"))
    dtype = cloud_dtype(list(_get(msg, "fields")), point_step, bool(_get(msg, "is_bigendian")))
    raw = _get(msg, "data")
    buf = raw if isinstance(raw, (bytes, bytearray, memoryview, np.ndarray)) else bytes(raw)
    data = np.frombuffer(buf, dtype=np.uint8)
    if height > 1 and row_step < width * point_step:
        raise PointCloudError(
            f"PointCloud2: row_step {row_step} is less than width*point_step {width}*{point_step}"
        )
    # A one-row cloud with row_step 0 is common from hand-written publishers.
    row = row_step if height > 1 or row_step >= width * point_step else width * point_step
    expected = height * row
    if data.size != expected:
        raise PointCloudError(
            f"PointCloud2: data has {data.size} bytes, expected height*row_step = "
            f"{height}*{row} = {expected} (width {width}, point_step {point_step})"
        )
    if height * width == 0:
        return np.zeros(0, dtype=dtype)
    grid = np.ndarray((height, width), dtype=dtype, buffer=data, strides=(row, point_step))
    return grid.reshape(-1)


def _scaled_intensity(values: np.ndarray) -> np.ndarray:
    """Intensity on the KITTI 0..1 scale (see the module docstring)."""
    out = values.astype(np.float32)
    top = float(out.max()) if out.size else 0.0
    if not np.isfinite(top):  # NaN or Inf among them (those points are dropped later)
        finite = out[np.isfinite(out)]
        top = float(finite.max()) if finite.size else 0.0
    if values.dtype.kind in "iu" and values.dtype.itemsize == 1:
        return out / 255.0
    if top > 255.0:
        return np.clip(out / 65535.0, 0.0, 1.0)
    if top > 1.0:
        return out / 255.0
    return out


def _relative_time(points: np.ndarray, names: tuple[str, ...], stamp_ns: int) -> np.ndarray | None:
    """Per-point time in seconds relative to stamp_ns, from `t`, `time` or `timestamp`."""
    if "t" in names:  # Ouster: uint32 ns since the start of the sweep
        return (points["t"].astype(np.float64) * 1e-9).astype(np.float32)
    for name in ("time", "timestamp"):
        if name not in names:
            continue
        v = points[name]
        if v.dtype.kind in "iu" and v.dtype.itemsize == 8:
            # 64-bit integer stamps (Livox, Hesai) are absolute nanoseconds.
            return ((v.astype(np.int64) - stamp_ns).astype(np.float64) * 1e-9).astype(np.float32)
        v = v.astype(np.float64)
        top = float(np.abs(v).max()) if v.size else 0.0
        if not np.isfinite(top):
            finite = v[np.isfinite(v)]
            top = float(np.abs(finite).max()) if finite.size else 0.0
        if top > _ABSOLUTE_TIME_NS:  # float64 epoch nanoseconds (Livox driver 2)
            return ((v - float(stamp_ns)) * 1e-9).astype(np.float32)
        if top > _ABSOLUTE_TIME_S:
            # Absolute seconds: subtract the stamp in two parts to keep float64 precision.
            sec, ns = divmod(int(stamp_ns), 1_000_000_000)
            v = (v - sec) - ns * 1e-9
        return v.astype(np.float32)
    return None


def decode_pointcloud2(msg: Any, stamp_ns: int | None = None) -> Scan:
    """A Scan from a decoded PointCloud2 message; NaN/Inf points dropped with all attributes."""
    points = _points(msg)
    names = points.dtype.names or ()
    missing = [a for a in ("x", "y", "z") if a not in names]
    if missing:
        raise PointCloudError(
            f"PointCloud2: fields x, y, z are required, missing {', '.join(missing)}; "
            f"fields present: {', '.join(names) or 'none'}"
        )
    shaped = [a for a in ("x", "y", "z") if points.dtype[a].shape != ()]
    if shaped:
        raise PointCloudError(
            f"PointCloud2: field {shaped[0]} has count {points.dtype[shaped[0]].shape[0]}, "
            "expected 1"
        )
    if stamp_ns is None:
        stamp_ns = header_stamp_ns(msg)
    xyz = np.stack([points[a].astype(np.float32) for a in ("x", "y", "z")], axis=1)
    name = next((n for n in INTENSITY_NAMES if n in names), None)
    intensity = _scaled_intensity(points[name]) if name else np.zeros(len(points), dtype=np.float32)
    name = next((n for n in RING_NAMES if n in names), None)
    ring = points[name].astype(np.int16) if name else None
    point_time = _relative_time(points, names, int(stamp_ns))

    # One sum says whether every value is finite (a sum that overflows only takes the long way)
    columns = (xyz, intensity) if point_time is None else (xyz, intensity, point_time)
    every = all(np.isfinite(c.sum(dtype=np.float64)) for c in columns)
    keep = None
    if not every:
        keep = np.isfinite(xyz).all(axis=1) & np.isfinite(intensity)
        if point_time is not None:
            keep &= np.isfinite(point_time)
    scan = Scan(
        stamp_ns=int(stamp_ns),
        xyz=xyz,
        intensity=intensity,
        ring=ring,
        point_time=point_time,
        frame_id=str(_get(_get(msg, "header"), "frame_id")) or "lidar",
    )
    return scan if keep is None or keep.all() else scan.select(keep)


def encode_pointcloud2(scan: Scan, frame_id: str | None = None) -> dict:
    """A PointCloud2 message as a dict for mcap_ros2's writer: x y z intensity [ring] [time]."""
    layout: list[tuple[str, int, np.ndarray]] = [
        ("x", FLOAT32, scan.xyz[:, 0]),
        ("y", FLOAT32, scan.xyz[:, 1]),
        ("z", FLOAT32, scan.xyz[:, 2]),
        ("intensity", FLOAT32, scan.intensity),
    ]
    if scan.ring is not None:
        layout.append(("ring", UINT16, scan.ring))
    if scan.point_time is not None:
        layout.append(("time", FLOAT32, scan.point_time))
    dtype = np.dtype([(n, "<" + DATATYPES[t]) for n, t, _ in layout])
    points = np.empty(len(scan), dtype=dtype)
    for n, _, values in layout:
        points[n] = values
    sec, nanosec = divmod(int(scan.stamp_ns), 1_000_000_000)
    return {
        "header": {
            "stamp": {"sec": sec, "nanosec": nanosec},
            "frame_id": frame_id or scan.frame_id,
        },
        "height": 1,
        "width": len(scan),
        "fields": [
            {"name": n, "offset": dtype.fields[n][1], "datatype": t, "count": 1}
            for n, t, _ in layout
        ],
        "is_bigendian": False,
        "point_step": dtype.itemsize,
        "row_step": dtype.itemsize * len(scan),
        "data": points.tobytes(),
        "is_dense": True,
    }
