# SPDX-License-Identifier: MIT
"""MCAP logs: round trips field for field, rosbag2 folders, and damaged or ambiguous logs."""

from __future__ import annotations

import logging

import numpy as np
import pytest
from mcap_ros2.writer import Writer as Ros2Writer

from cnnslam.errors import InputError, McapError
from cnnslam.geometry import make_pose, rpy_to_matrix
from cnnslam.io.info import format_info, log_info
from cnnslam.io.mcap import IMU, MSGDEFS, POINTCLOUD2, McapReader, McapWriter
from cnnslam.io.pointcloud2 import encode_pointcloud2
from cnnslam.io.registry import open_log
from cnnslam.types import Scan

T0 = 1_600_000_000_000_000_000


def make_scans(n: int, points: int = 500, seed: int = 0, t0: int = T0) -> list[Scan]:
    rng = np.random.default_rng(seed)
    return [
        Scan(
            stamp_ns=t0 + k * 100_000_000 + 7,
            xyz=rng.normal(scale=20, size=(points, 3)).astype(np.float32),
            intensity=rng.random(points).astype(np.float32),
            ring=rng.integers(0, 64, points).astype(np.int16),
            point_time=(rng.random(points) * 0.1 - 0.05).astype(np.float32),
            frame_id="velodyne",
        )
        for k in range(n)
    ]


def assert_same_scans(got: list[Scan], want: list[Scan]) -> None:
    assert len(got) == len(want)
    for a, b in zip(got, want, strict=True):
        assert a.stamp_ns == b.stamp_ns and a.frame_id == b.frame_id
        for name in ("xyz", "intensity", "ring", "point_time"):
            np.testing.assert_array_equal(getattr(a, name), getattr(b, name))


def poses(k: int) -> np.ndarray:
    return np.stack(
        [make_pose(rpy_to_matrix(0.1 * i, -0.2, 0.3 * i), [i, 2.0 * i, -0.5]) for i in range(k)]
    )


@pytest.mark.parametrize("compression", ["zstd", "lz4", "none"])
def test_round_trip_scans_imu_poses(tmp_path, compression):
    scans = make_scans(4)
    rng = np.random.default_rng(3)
    imu_t = T0 + np.arange(40) * 10_000_000
    gyro, accel = rng.normal(size=(40, 3)), rng.normal(size=(40, 3))
    path = tmp_path / "log.mcap"
    with McapWriter(path, compression=compression) as w:
        for s in scans:
            w.write_scan(s)
        w.write_imu(imu_t, gyro, accel)
        w.write_pose(imu_t[:5], poses(5))
    assert not list(tmp_path.glob(".*.tmp"))  # the temporary file was renamed into place
    r = McapReader(path)
    assert (r.lidar_topic, r.imu_topic, r.gt_topic) == (
        "/velodyne_points",
        "/imu/data",
        "/ground_truth",
    )
    assert len(r) == 4 and not r.truncated
    assert_same_scans(list(r), scans)
    imu = r.imu()
    np.testing.assert_array_equal(imu.stamp_ns, imu_t)
    np.testing.assert_array_equal(imu.gyro, gyro)
    np.testing.assert_array_equal(imu.accel, accel)
    assert imu.frame_id == "imu" and imu.orientation is None
    gt = r.ground_truth()
    np.testing.assert_array_equal(gt.stamp_ns, imu_t[:5])
    np.testing.assert_allclose(gt.T, poses(5), atol=1e-12)
    topics = {t.topic: t for t in r.summary()}
    assert topics["/imu/data"].count == 40 and topics["/imu/data"].type == IMU
    assert (topics["/velodyne_points"].first_ns, topics["/velodyne_points"].last_ns) == (
        scans[0].stamp_ns,
        scans[-1].stamp_ns,
    )


def test_odometry_ground_truth_and_orientation(tmp_path):
    path = tmp_path / "odom.mcap"
    q = np.tile([0.0, 0.0, np.sin(0.25), np.cos(0.25)], (3, 1))
    with McapWriter(path) as w:
        w.write_scan(make_scans(1)[0])
        w.write_pose(T0 + np.arange(3), poses(3), topic="/odom", as_odometry=True)
        w.write_imu(T0 + np.arange(3), np.zeros((3, 3)), np.ones((3, 3)), orientation=q)
    r = McapReader(path)
    assert r.gt_topic == "/odom"
    np.testing.assert_allclose(r.ground_truth().T, poses(3), atol=1e-12)
    np.testing.assert_allclose(r.imu().orientation, q)


def test_writer_failure_leaves_no_file(tmp_path):
    path = tmp_path / "never.mcap"
    with pytest.raises(RuntimeError), McapWriter(path) as w:
        w.write_scan(make_scans(1)[0])
        raise RuntimeError("boom")
    assert list(tmp_path.iterdir()) == []


def test_rosbag2_folder_with_several_files(tmp_path):
    bag = tmp_path / "bag"
    bag.mkdir()
    scans = make_scans(6)
    # Recording order differs from the sorted names: metadata decides.
    for name, part in (("z_0.mcap", scans[:3]), ("a_1.mcap", scans[3:])):
        with McapWriter(bag / name) as w:
            for s in part:
                w.write_scan(s)
    (bag / "metadata.yaml").write_text(
        "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: mcap\n"
        "  relative_file_paths:\n    - z_0.mcap\n    - a_1.mcap\n"
    )
    r = open_log(bag)
    assert isinstance(r, McapReader) and [p.name for p in r.files] == ["z_0.mcap", "a_1.mcap"]
    assert len(r) == 6
    assert_same_scans(list(r), scans)


def test_truncated_log_reads_complete_messages(tmp_path, caplog):
    scans = make_scans(10, points=2000)
    path = tmp_path / "cut.mcap"
    with McapWriter(path, chunk_size=10_000) as w:  # one scan a chunk
        for s in scans:
            w.write_scan(s)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with caplog.at_level(logging.WARNING):
        r = McapReader(path)
        got = list(r)
    assert r.truncated and 2 <= len(got) < 10
    assert_same_scans(got, scans[: len(got)])
    assert f"truncated (no summary or footer); read the {len(got)} complete messages" in caplog.text


def test_not_an_mcap_file(tmp_path):
    path = tmp_path / "notes.mcap"
    path.write_text("hello, I am a text file\n")
    with pytest.raises(McapError, match=r"notes.mcap: not an MCAP file \(expected magic"):
        McapReader(path)
    (tmp_path / "empty.mcap").write_bytes(b"")
    with pytest.raises(McapError, match="not an MCAP file"):
        McapReader(tmp_path / "empty.mcap")
    with pytest.raises(McapError, match="no such MCAP file"):
        McapReader(tmp_path / "absent.mcap")


def test_no_lidar_topic_lists_topics(tmp_path):
    path = tmp_path / "imu_only.mcap"
    with McapWriter(path) as w:
        w.write_imu([T0], np.zeros((1, 3)), np.zeros((1, 3)))
    with pytest.raises(
        McapError,
        match=r"no sensor_msgs/msg/PointCloud2 topics; topics: "
        r"/imu/data \[sensor_msgs/msg/Imu\].*--lidar-topic",
    ):
        McapReader(path)


def test_several_lidar_topics_need_an_override(tmp_path):
    path = tmp_path / "two.mcap"
    a, b = make_scans(2, seed=1), make_scans(2, seed=2)
    with McapWriter(path) as w:
        for s, t in zip(a, b, strict=True):
            w.write_scan(s, topic="/front")
            w.write_scan(t, topic="/rear")
    with pytest.raises(
        McapError,
        match=r"several .* topics; topics: /front .*, /rear .*"
        r"--lidar-topic",
    ):
        McapReader(path)
    assert_same_scans(list(McapReader(path, lidar_topic="/rear")), b)
    with pytest.raises(McapError, match="--lidar-topic /side not in the log"):
        McapReader(path, lidar_topic="/side")
    with pytest.raises(McapError, match="--imu-topic /front is sensor_msgs/msg/PointCloud2"):
        McapReader(path, lidar_topic="/front", imu_topic="/front")


def _raw_log(path, items):
    """A log whose log times differ from header stamps: items are (log_time, message or bytes)."""
    with open(path, "wb") as f:
        w = Ros2Writer(f)
        schema = w.register_msgdef(POINTCLOUD2, MSGDEFS[POINTCLOUD2])
        for log_time, msg in items:
            if isinstance(msg, bytes):  # damaged CDR straight into the channel
                w._writer.add_message(
                    channel_id=w._channel_ids["/points"],
                    log_time=log_time,
                    publish_time=log_time,
                    data=msg,
                    sequence=0,
                )
            else:
                w.write_message("/points", schema, msg, log_time=log_time)
        w.finish()


def test_disorder_repeats_empty_and_corrupted_scans(tmp_path, caplog):
    scans = make_scans(6)
    empty = Scan(T0 + 55, np.zeros((0, 3), np.float32), np.zeros(0, np.float32))
    bad_len = encode_pointcloud2(scans[0])
    bad_len["data"] = bad_len["data"][:-3]
    items = [
        (0, encode_pointcloud2(scans[2])),
        (1, encode_pointcloud2(scans[0])),
        (2, encode_pointcloud2(scans[1])),
        (3, encode_pointcloud2(scans[1])),  # repeat
        (4, encode_pointcloud2(empty)),
        (5, bad_len),
        (6, b"\x00\x01\x00\x00garbage"),
        (7, encode_pointcloud2(scans[5])),
        (8, encode_pointcloud2(scans[3])),
        (9, encode_pointcloud2(scans[4])),
    ]
    path = tmp_path / "messy.mcap"
    _raw_log(path, items)
    with caplog.at_level(logging.WARNING):
        got = list(McapReader(path))
    assert_same_scans(got, scans)
    for text in ("skipped 1 repeated scans", "skipped 1 empty scans", "skipped 2 corrupted scans"):
        assert text in caplog.text


def test_damaged_chunk_is_a_clear_error(tmp_path):
    path = tmp_path / "flip.mcap"
    with McapWriter(path, compression="zstd", chunk_size=10_000) as w:
        for s in make_scans(3, points=2000):
            w.write_scan(s)
    data = bytearray(path.read_bytes())
    mid = len(data) // 2
    data[mid : mid + 64] = b"\xff" * 64
    path.write_bytes(bytes(data))
    with pytest.raises(McapError, match="flip.mcap: damaged data after"):
        list(McapReader(path))


def test_info_and_registry(tmp_path):
    path = tmp_path / "log.mcap"
    with McapWriter(path) as w:
        for s in make_scans(5, points=300):
            w.write_scan(s)
        w.write_imu(T0 + np.arange(11) * 50_000_000, np.zeros((11, 3)), np.zeros((11, 3)))
    info = log_info(path)
    assert info["duration_s"] == pytest.approx(0.5, abs=1e-6)
    rates = {t["topic"]: t["rate_hz"] for t in info["topics"]}
    assert rates["/velodyne_points"] == pytest.approx(10.0) and rates["/imu/data"] == pytest.approx(
        20.0
    )
    assert [f["name"] for f in info["lidar_fields"]] == ["x", "y", "z", "intensity", "ring", "time"]
    assert info["points_per_scan"] == {"min": 300, "mean": 300.0, "max": 300, "sampled": 5}
    text = format_info(info)
    assert "Topic: /velodyne_points | Type: sensor_msgs/msg/PointCloud2 | Count: 5" in text
    assert "Duration:          0.500 s" in text
    # Start and end in ISO-8601 UTC, not raw epoch seconds.
    assert info["start_ns"] == T0  # 1.6e9 s after the epoch
    assert "Start:             2020-09-13T12:26:40.000000Z" in text
    assert "End:               2020-09-13T12:26:40.500000Z" in text
    with pytest.raises(InputError, match=r"nolog.mcap: log not found$"):
        log_info(tmp_path / "nolog.mcap")  # the words `cnnslam map` uses
    (tmp_path / "junk").mkdir()
    with pytest.raises(
        InputError,
        match=r"junk: not a log we can read \(found a folder\); "
        r"expected a .mcap file; a rosbag2 folder",
    ):
        open_log(tmp_path / "junk")


@pytest.mark.parametrize("fraction", [0.001, 0.1, 0.37, 0.81, 0.999])
def test_cut_anywhere_never_raises_a_traceback(tmp_path, fraction):
    scans = make_scans(6, points=1500)
    path = tmp_path / "cut.mcap"
    with McapWriter(path, chunk_size=10_000) as w:
        w.write_imu(T0 + np.arange(3), np.zeros((3, 3)), np.zeros((3, 3)))
        for s in scans:
            w.write_scan(s)
    data = path.read_bytes()
    path.write_bytes(data[: int(len(data) * fraction)])
    try:
        got = list(McapReader(path))
    except McapError as e:  # cut before the first scan: no LiDAR topic left to read
        assert "no sensor_msgs/msg/PointCloud2 topics" in str(e)
        return
    assert_same_scans(got, scans[: len(got)])


def test_unindexed_log_is_streamed_without_warning(tmp_path, caplog):
    from mcap.writer import Writer as PlainWriter
    from mcap_ros2._dynamic import serialize_dynamic

    scans = make_scans(3)
    encode = serialize_dynamic(POINTCLOUD2, MSGDEFS[POINTCLOUD2])[POINTCLOUD2]
    path = tmp_path / "plain.mcap"
    with open(path, "wb") as f:
        w = PlainWriter(f, use_chunking=False, use_summary_offsets=False)
        w.start(profile="ros2")
        sid = w.register_schema(POINTCLOUD2, "ros2msg", MSGDEFS[POINTCLOUD2].encode())
        cid = w.register_channel("/velodyne_points", "cdr", sid)
        for s in reversed(scans):  # file order is not time order
            w.add_message(cid, s.stamp_ns, encode(encode_pointcloud2(s)), s.stamp_ns)
        w.finish()
    with caplog.at_level(logging.WARNING):
        r = McapReader(path)
        assert_same_scans(list(r), scans)
    assert not r.truncated and "truncated" not in caplog.text


def test_several_ground_truth_topics_are_ignored_with_a_warning(tmp_path, caplog):
    path = tmp_path / "gt2.mcap"
    scans = make_scans(3)
    stamps = np.array([s.stamp_ns for s in scans])
    T = np.tile(np.eye(4), (3, 1, 1))
    T[:, 0, 3] = [0.0, 1.0, 2.0]
    with McapWriter(path) as w:
        for s in scans:
            w.write_scan(s)
        w.write_pose(stamps, T, topic="/ground_truth")
        odom = T.copy()
        odom[:, 1, 3] = 5.0
        w.write_pose(stamps, odom, topic="/odom", as_odometry=True)
    with caplog.at_level("WARNING"):
        reader = McapReader(path)
    assert reader.ground_truth() is None and len(list(reader)) == 3
    assert "several" in caplog.text and "--gt-topic" in caplog.text
    gt = McapReader(path, gt_topic="/ground_truth").ground_truth()
    assert np.allclose(gt.T[:, 0, 3], [0.0, 1.0, 2.0])


def test_imu_and_ground_truth_read_in_one_pass_over_many_chunks(tmp_path):
    """IMU and ground truth interleaved with the scans over many chunks (as a recorder writes
    them) come back whole and in stamp order from the one two-thread pass; a damaged chunk in
    that pass is a clear error."""
    rng = np.random.default_rng(5)
    scans = make_scans(12, points=2000)
    path = tmp_path / "many.mcap"
    imu_t = T0 + np.arange(120) * 10_000_000
    gyro, accel = rng.normal(size=(120, 3)), rng.normal(size=(120, 3))
    with McapWriter(path, chunk_size=10_000) as w:  # a chunk a scan
        for k, s in enumerate(scans):
            w.write_scan(s)
            w.write_imu(
                imu_t[10 * k : 10 * k + 10], gyro[10 * k : 10 * k + 10], accel[10 * k : 10 * k + 10]
            )
            w.write_pose(imu_t[10 * k : 10 * k + 1], poses(12)[k : k + 1])
    r = McapReader(path)
    assert len(r._files[0].chunk_indexes) >= 12
    imu, gt = r.imu(), r.ground_truth()
    np.testing.assert_array_equal(imu.stamp_ns, imu_t)
    np.testing.assert_array_equal(imu.gyro, gyro)
    np.testing.assert_array_equal(imu.accel, accel)
    np.testing.assert_array_equal(gt.stamp_ns, imu_t[::10])
    np.testing.assert_allclose(gt.T, poses(12), atol=1e-12)
    assert_same_scans(list(r), scans)
    data = bytearray(path.read_bytes())
    mid = len(data) // 2
    data[mid : mid + 64] = b"\xff" * 64
    path.write_bytes(bytes(data))
    with pytest.raises(McapError, match="many.mcap: damaged data after"):
        McapReader(path).imu()


def test_a_corrupted_imu_message_is_counted_under_its_own_topic(tmp_path, caplog):
    """The one pass reads IMU and ground truth together: a message that does not decode is
    reported under the topic it came from, whichever of the two was asked for first."""
    path = tmp_path / "bad_imu.mcap"
    with McapWriter(path) as w:
        w.write_scan(make_scans(1)[0])
        w.write_imu(T0 + np.arange(5), np.zeros((5, 3)), np.zeros((5, 3)))
        w.write_pose(T0 + np.arange(3), poses(3))
        w._writer._writer.add_message(
            channel_id=w._writer._channel_ids["/imu/data"],
            log_time=T0 + 10,
            publish_time=T0 + 10,
            data=b"\x00\x01\x00\x00\x07",
            sequence=0,
        )
    r = McapReader(path)
    with caplog.at_level(logging.WARNING):
        assert len(r.ground_truth().T) == 3
    assert "/imu/data: skipped 1 corrupted messages" in caplog.text
    assert "/ground_truth: skipped" not in caplog.text
    assert len(r.imu()) == 5
