# SPDX-License-Identifier: MIT
"""Interop: logs written by the rosbags package read by cnnslam, and the other way round."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

rosbags = pytest.importorskip("rosbags")

with warnings.catch_warnings():  # the module warns that it is deprecated; it is the reference
    warnings.simplefilter("ignore", DeprecationWarning)
    from mcap_ros2.reader import read_ros2_messages  # noqa: E402
from rosbags.highlevel import AnyReader  # noqa: E402
from rosbags.rosbag2 import StoragePlugin, Writer  # noqa: E402
from rosbags.typesys import Stores, get_typestore  # noqa: E402

from cnnslam.geometry import make_pose, matrix_to_quat, rot_z  # noqa: E402
from cnnslam.io.mcap import McapWriter  # noqa: E402
from cnnslam.io.registry import open_log  # noqa: E402
from cnnslam.types import Scan  # noqa: E402

STORE = get_typestore(Stores.ROS2_HUMBLE)
T0 = 1_700_000_000_250_000_000
N = 64


def _points(seed):
    rng = np.random.default_rng(seed)
    dtype = np.dtype(
        {
            "names": ["x", "y", "z", "intensity", "ring", "time"],
            "formats": ["<f4", "<f4", "<f4", "<f4", "<u2", "<f4"],
            "offsets": [0, 4, 8, 16, 20, 24],
            "itemsize": 32,
        }
    )  # Velodyne-like padding
    p = np.zeros(N, dtype=dtype)
    p["x"], p["y"], p["z"] = rng.normal(scale=10, size=(3, N)).astype(np.float32)
    p["intensity"] = rng.integers(0, 256, N).astype(np.float32)  # the driver's 0..255 scale
    p["ring"] = rng.integers(0, 32, N)
    p["time"] = (rng.random(N) * 0.1).astype(np.float32)
    return p


def _ros_stamp(ns):
    Time = STORE.types["builtin_interfaces/msg/Time"]
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def _write_rosbags_bag(path: Path, clouds, poses):
    t = STORE.types
    Header, PointField = t["std_msgs/msg/Header"], t["sensor_msgs/msg/PointField"]
    fields = [
        PointField(name=n, offset=o, datatype=d, count=1)
        for n, o, d in [
            ("x", 0, 7),
            ("y", 4, 7),
            ("z", 8, 7),
            ("intensity", 16, 7),
            ("ring", 20, 4),
            ("time", 24, 7),
        ]
    ]
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        c_pc = w.add_connection("/points", "sensor_msgs/msg/PointCloud2", typestore=STORE)
        c_imu = w.add_connection("/imu", "sensor_msgs/msg/Imu", typestore=STORE)
        c_gt = w.add_connection("/gt", "geometry_msgs/msg/PoseStamped", typestore=STORE)
        for k, pts in enumerate(clouds):
            ns = T0 + k * 100_000_000
            msg = t["sensor_msgs/msg/PointCloud2"](
                header=Header(stamp=_ros_stamp(ns), frame_id="velodyne"),
                height=1,
                width=N,
                fields=fields,
                is_bigendian=False,
                point_step=32,
                row_step=32 * N,
                data=np.frombuffer(pts.tobytes(), dtype=np.uint8),
                is_dense=True,
            )
            w.write(c_pc, ns, STORE.serialize_cdr(msg, msg.__msgtype__))
            V3, Q = t["geometry_msgs/msg/Vector3"], t["geometry_msgs/msg/Quaternion"]
            imu = t["sensor_msgs/msg/Imu"](
                header=Header(stamp=_ros_stamp(ns), frame_id="imu_link"),
                orientation=Q(x=0.0, y=0.0, z=0.0, w=1.0),
                orientation_covariance=np.array([-1.0] + [0.0] * 8),
                angular_velocity=V3(x=0.1 * k, y=0.2, z=0.3),
                angular_velocity_covariance=np.zeros(9),
                linear_acceleration=V3(x=1.0, y=2.0, z=9.8 + k),
                linear_acceleration_covariance=np.zeros(9),
            )
            w.write(c_imu, ns, STORE.serialize_cdr(imu, imu.__msgtype__))
            q = matrix_to_quat(poses[k][:3, :3])
            pose = t["geometry_msgs/msg/PoseStamped"](
                header=Header(stamp=_ros_stamp(ns), frame_id="world"),
                pose=t["geometry_msgs/msg/Pose"](
                    position=t["geometry_msgs/msg/Point"](*poses[k][:3, 3]),
                    orientation=Q(x=q[0], y=q[1], z=q[2], w=q[3]),
                ),
            )
            w.write(c_gt, ns, STORE.serialize_cdr(pose, pose.__msgtype__))


def test_rosbags_written_bag_read_by_cnnslam(tmp_path):
    clouds = [_points(k) for k in range(3)]
    poses = [make_pose(rot_z(0.2 * k), [k, -k, 0.5]) for k in range(3)]
    bag = tmp_path / "bag"
    _write_rosbags_bag(bag, clouds, poses)
    r = open_log(bag)
    assert (r.lidar_topic, r.imu_topic, r.gt_topic) == ("/points", "/imu", "/gt")
    scans = list(r)
    assert len(scans) == 3
    for k, (s, p) in enumerate(zip(scans, clouds, strict=True)):
        assert s.stamp_ns == T0 + k * 100_000_000 and s.frame_id == "velodyne"
        np.testing.assert_array_equal(s.xyz, np.stack([p["x"], p["y"], p["z"]], 1))
        np.testing.assert_allclose(s.intensity, p["intensity"] / 255.0, rtol=1e-6)
        np.testing.assert_array_equal(s.ring, p["ring"])
        np.testing.assert_array_equal(s.point_time, p["time"])
    imu = r.imu()
    np.testing.assert_allclose(imu.gyro[:, 0], [0.0, 0.1, 0.2])
    np.testing.assert_allclose(imu.accel[:, 2], [9.8, 10.8, 11.8])
    assert imu.frame_id == "imu_link" and imu.orientation is None
    np.testing.assert_allclose(r.ground_truth().T, np.stack(poses), atol=1e-12)


def test_cnnslam_log_read_by_rosbags_and_mcap_ros2(tmp_path):
    rng = np.random.default_rng(7)
    scan = Scan(
        T0,
        rng.normal(size=(N, 3)).astype(np.float32),
        rng.random(N).astype(np.float32),
        rng.integers(0, 64, N).astype(np.int16),
        rng.random(N).astype(np.float32),
    )
    T = make_pose(rot_z(0.4), [1.0, 2.0, 3.0])
    path = tmp_path / "log.mcap"
    with McapWriter(path) as w:
        w.write_scan(scan, frame_id="velodyne")
        w.write_imu([T0], [[0.1, 0.2, 0.3]], [[1.0, 2.0, 3.0]])
        w.write_pose(T0, T)
        w.write_pose(T0, T, topic="/odom", as_odometry=True)

    got = {}
    with AnyReader([path]) as reader:
        for conn, stamp, raw in reader.messages():
            got[conn.topic] = (conn.msgtype, stamp, reader.deserialize(raw, conn.msgtype))
    msgtype, stamp, pc = got["/velodyne_points"]
    assert msgtype == "sensor_msgs/msg/PointCloud2" and stamp == T0
    assert pc.header.frame_id == "velodyne" and pc.width == N
    dtype = np.dtype(
        {
            "names": [f.name for f in pc.fields],
            "formats": [{7: "<f4", 4: "<u2"}[f.datatype] for f in pc.fields],
            "offsets": [f.offset for f in pc.fields],
            "itemsize": pc.point_step,
        }
    )
    pts = np.frombuffer(pc.data.tobytes(), dtype=dtype)
    np.testing.assert_array_equal(np.stack([pts["x"], pts["y"], pts["z"]], 1), scan.xyz)
    np.testing.assert_array_equal(pts["intensity"], scan.intensity)
    np.testing.assert_array_equal(pts["ring"], scan.ring)
    np.testing.assert_array_equal(pts["time"], scan.point_time)
    imu = got["/imu/data"][2]
    assert (imu.angular_velocity.z, imu.linear_acceleration.y) == (0.3, 2.0)
    pose = got["/ground_truth"][2].pose
    assert (pose.position.x, pose.position.z) == (1.0, 3.0)
    assert got["/odom"][2].child_frame_id == "lidar"

    seen = {m.channel.topic: m.ros_msg for m in read_ros2_messages(str(path))}
    assert set(seen) == {"/velodyne_points", "/imu/data", "/ground_truth", "/odom"}
    assert seen["/velodyne_points"].width == N
    q = seen["/ground_truth"].pose.orientation
    np.testing.assert_allclose([q.x, q.y, q.z, q.w], matrix_to_quat(T[:3, :3]))
