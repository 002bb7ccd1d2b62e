# SPDX-License-Identifier: MIT
"""PointCloud2 decoding: hand-built byte buffers with known answers, and bad input."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import pc2_msg, structured_bytes

from cnnslam.errors import PointCloudError
from cnnslam.io.pointcloud2 import (
    FLOAT32,
    FLOAT64,
    INT8,
    UINT8,
    UINT16,
    UINT32,
    decode_pointcloud2,
    encode_pointcloud2,
)
from cnnslam.types import Scan

STAMP = 1_500_000_000_123_456_789
X = np.array([1.5, -2.25, 3.0, 100.125])
Y = np.array([0.5, 4.0, -6.5, 0.0])
Z = np.array([-1.0, 0.25, 2.0, -0.5])


@pytest.mark.parametrize("bigendian", [False, True])
def test_odd_layout_with_padding_and_mixed_types(bigendian):
    # Fields out of order, gaps between them, FLOAT64 x, INT8 flag, UINT16 ring, UINT8 intensity.
    e = ">" if bigendian else "<"
    layout = [
        ("intensity", 0, "u1"),
        ("flag", 1, "i1"),
        ("ring", 2, e + "u2"),
        ("x", 8, e + "f8"),
        ("z", 16, e + "f4"),
        ("t", 20, e + "u4"),
        ("y", 28, e + "f4"),
    ]
    cols = {
        "intensity": [0, 51, 255, 102],
        "flag": [-3, 0, 7, -128],
        "ring": [0, 63, 17, 1000],
        "x": X,
        "y": Y,
        "z": Z,
        "t": [0, 25_000_000, 50_000_000, 99_999_999],
    }
    types = {
        "intensity": UINT8,
        "flag": INT8,
        "ring": UINT16,
        "x": FLOAT64,
        "z": FLOAT32,
        "t": UINT32,
        "y": FLOAT32,
    }
    msg = pc2_msg(
        [(n, o, types[n]) for n, o, _ in layout],
        structured_bytes(layout, 36, cols),
        width=4,
        point_step=36,
        bigendian=bigendian,
    )
    scan = decode_pointcloud2(msg)
    assert scan.stamp_ns == STAMP and scan.frame_id == "lidar"
    assert scan.xyz.dtype == np.float32 and scan.xyz.shape == (4, 3)
    np.testing.assert_array_equal(scan.xyz, np.stack([X, Y, Z], 1).astype(np.float32))
    np.testing.assert_allclose(scan.intensity, np.array([0, 51, 255, 102]) / 255.0, rtol=1e-6)
    np.testing.assert_array_equal(scan.ring, [0, 63, 17, 1000])
    assert scan.ring.dtype == np.int16
    np.testing.assert_allclose(scan.point_time, [0.0, 0.025, 0.05, 0.099999999], atol=1e-7)
    assert scan.point_time.dtype == np.float32


@pytest.mark.parametrize("datatype", range(1, 9))
@pytest.mark.parametrize("bigendian", [False, True])
def test_every_datatype_for_xyz(datatype, bigendian):
    fmt = {1: "i1", 2: "u1", 3: "i2", 4: "u2", 5: "i4", 6: "u4", 7: "f4", 8: "f8"}[datatype]
    fmt = (">" if bigendian else "<") + fmt
    size = np.dtype(fmt).itemsize
    layout = [("z", 0, fmt), ("y", size, fmt), ("x", 2 * size, fmt)]
    cols = {"x": [1, 2, 100], "y": [3, 4, 5], "z": [6, 7, 127]}
    msg = pc2_msg(
        [(n, o, datatype) for n, o, _ in layout],
        structured_bytes(layout, 3 * size, cols),
        width=3,
        point_step=3 * size,
        bigendian=bigendian,
    )
    scan = decode_pointcloud2(msg)
    np.testing.assert_array_equal(scan.xyz, [[1, 3, 6], [2, 4, 7], [100, 5, 127]])
    assert scan.ring is None and scan.point_time is None
    np.testing.assert_array_equal(scan.intensity, np.zeros(3, np.float32))


def test_organised_cloud_with_row_padding():
    layout = [("x", 0, "<f4"), ("y", 4, "<f4"), ("z", 8, "<f4"), ("intensity", 12, "<f4")]
    xyz = np.arange(18, dtype=np.float32).reshape(6, 3)
    rows = []
    for r in range(2):  # 2 rows x 3 columns, 10 bytes of padding after each row
        cols = {
            "x": xyz[3 * r : 3 * r + 3, 0],
            "y": xyz[3 * r : 3 * r + 3, 1],
            "z": xyz[3 * r : 3 * r + 3, 2],
            "intensity": [0.1, 0.2, 0.3],
        }
        rows.append(structured_bytes(layout, 16, cols) + b"\xee" * 10)
    fields = [(n, o, FLOAT32) for n, o, _ in layout]
    msg = pc2_msg(fields, b"".join(rows), width=3, height=2, point_step=16, row_step=58)
    scan = decode_pointcloud2(msg)
    np.testing.assert_array_equal(scan.xyz, xyz)
    np.testing.assert_allclose(scan.intensity, [0.1, 0.2, 0.3] * 2, rtol=1e-6)  # 0..1 kept


def test_nan_points_removed_with_their_attributes():
    layout = [
        ("x", 0, "<f4"),
        ("y", 4, "<f4"),
        ("z", 8, "<f4"),
        ("intensity", 12, "<f4"),
        ("ring", 16, "<u2"),
        ("time", 20, "<f4"),
    ]
    cols = {
        "x": [1, np.nan, 3, 4, np.inf],
        "y": [1, 2, 3, np.nan, 5],
        "z": [1, 2, 3, 4, 5],
        "intensity": [10, 20, 30, 40, 50],
        "ring": [1, 2, 3, 4, 5],
        "time": [-0.05, -0.04, -0.03, -0.02, -0.01],
    }
    fields = [
        ("x", 0, FLOAT32),
        ("y", 4, FLOAT32),
        ("z", 8, FLOAT32),
        ("intensity", 12, FLOAT32),
        ("ring", 16, UINT16),
        ("time", 20, FLOAT32),
    ]
    scan = decode_pointcloud2(pc2_msg(fields, structured_bytes(layout, 24, cols), 5, 24))
    assert len(scan) == 2
    np.testing.assert_array_equal(scan.xyz, [[1, 1, 1], [3, 3, 3]])
    np.testing.assert_allclose(scan.intensity, [10 / 255, 30 / 255], rtol=1e-6)
    np.testing.assert_array_equal(scan.ring, [1, 3])
    np.testing.assert_allclose(scan.point_time, [-0.05, -0.03], rtol=1e-6)


def test_absolute_timestamp_and_alternative_names():
    layout = [
        ("x", 0, "<f4"),
        ("y", 4, "<f4"),
        ("z", 8, "<f4"),
        ("reflectivity", 12, "<u2"),
        ("channel", 14, "<u2"),
        ("timestamp", 16, "<f8"),
    ]
    stamp_s = STAMP * 1e-9
    cols = {
        "x": [1, 2],
        "y": [0, 0],
        "z": [0, 0],
        "reflectivity": [0, 255],
        "channel": [5, 6],
        "timestamp": [stamp_s + 0.001, stamp_s + 0.0995],
    }
    fields = [
        ("x", 0, FLOAT32),
        ("y", 4, FLOAT32),
        ("z", 8, FLOAT32),
        ("reflectivity", 12, UINT16),
        ("channel", 14, UINT16),
        ("timestamp", 16, FLOAT64),
    ]
    scan = decode_pointcloud2(pc2_msg(fields, structured_bytes(layout, 24, cols), 2, 24))
    np.testing.assert_allclose(
        scan.point_time, [0.001, 0.0995], atol=1e-6
    )  # float64 epoch: ~0.2 us
    np.testing.assert_allclose(scan.intensity, [0.0, 1.0])
    np.testing.assert_array_equal(scan.ring, [5, 6])
    assert decode_pointcloud2(
        pc2_msg(fields, structured_bytes(layout, 24, cols), 2, 24), stamp_ns=STAMP + 1_000_000
    ).point_time[0] == pytest.approx(0.0, abs=1e-6)


def test_encode_decode_round_trip():
    rng = np.random.default_rng(1)
    scan = Scan(
        STAMP,
        rng.normal(size=(50, 3)).astype(np.float32),
        rng.random(50).astype(np.float32),
        rng.integers(0, 64, 50).astype(np.int16),
        (rng.random(50) * 0.1).astype(np.float32),
        frame_id="velodyne",
    )
    msg = encode_pointcloud2(scan)
    assert [f["name"] for f in msg["fields"]] == ["x", "y", "z", "intensity", "ring", "time"]
    back = decode_pointcloud2(msg)
    for a in ("xyz", "intensity", "ring", "point_time"):
        np.testing.assert_array_equal(getattr(back, a), getattr(scan, a))
    assert back.stamp_ns == STAMP and back.frame_id == "velodyne"
    bare = encode_pointcloud2(Scan(STAMP, scan.xyz, scan.intensity), frame_id="x")
    assert [f["name"] for f in bare["fields"]] == ["x", "y", "z", "intensity"]


def test_fields_lacking_xyz_rejected():
    layout = [("x", 0, "<f4"), ("intensity", 4, "<f4")]
    msg = pc2_msg(
        [("x", 0, FLOAT32), ("intensity", 4, FLOAT32)],
        structured_bytes(layout, 8, {"x": [1.0]}),
        1,
        8,
    )
    with pytest.raises(PointCloudError, match=r"missing y, z; fields present: x, intensity"):
        decode_pointcloud2(msg)


def test_wrong_data_length_rejected():
    fields = [("x", 0, FLOAT32), ("y", 4, FLOAT32), ("z", 8, FLOAT32)]
    with pytest.raises(PointCloudError, match=r"data has 20 bytes, expected .* = 24"):
        decode_pointcloud2(pc2_msg(fields, b"\0" * 20, width=2, point_step=12))
    with pytest.raises(PointCloudError, match="row_step 20 is less than"):
        decode_pointcloud2(pc2_msg(fields, b"\0" * 40, 2, 12, height=2, row_step=20))


def test_unknown_datatype_and_field_outside_point_rejected():
    with pytest.raises(PointCloudError, match=r"'y': unknown datatype 9"):
        decode_pointcloud2(pc2_msg([("x", 0, 7), ("y", 4, 9), ("z", 8, 7)], b"\0" * 12, 1, 12))
    with pytest.raises(PointCloudError, match=r"'z': bytes 8..16 lie outside point_step 12"):
        decode_pointcloud2(pc2_msg([("x", 0, 7), ("y", 4, 7), ("z", 8, 8)], b"\0" * 12, 1, 12))


def test_empty_cloud_is_an_empty_scan():
    fields = [("x", 0, FLOAT32), ("y", 4, FLOAT32), ("z", 8, FLOAT32)]
    scan = decode_pointcloud2(pc2_msg(fields, b"", width=0, point_step=12))
    assert len(scan) == 0 and scan.xyz.shape == (0, 3)


def test_livox_float64_nanosecond_timestamps():
    layout = [("x", 0, "<f4"), ("y", 4, "<f4"), ("z", 8, "<f4"), ("timestamp", 16, "<f8")]
    cols = {
        "x": [1, 2],
        "y": [0, 0],
        "z": [0, 0],
        "timestamp": [float(STAMP), float(STAMP + 50_000_000)],
    }
    fields = [("x", 0, FLOAT32), ("y", 4, FLOAT32), ("z", 8, FLOAT32), ("timestamp", 16, FLOAT64)]
    scan = decode_pointcloud2(pc2_msg(fields, structured_bytes(layout, 24, cols), 2, 24))
    np.testing.assert_allclose(scan.point_time, [0.0, 0.05], atol=1e-6)


def test_xyz_with_count_above_one_rejected():
    msg = pc2_msg(
        [("x", 0, FLOAT32), ("y", 8, FLOAT32), ("z", 12, FLOAT32)],
        b"\0" * 16,
        1,
        16,
        counts={"x": 2},
    )
    with pytest.raises(PointCloudError, match="field x has count 2, expected 1"):
        decode_pointcloud2(msg)
