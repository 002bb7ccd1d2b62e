# SPDX-License-Identifier: MIT
"""KITTI odometry and raw readers: real partial download, synthetic raw drive, conversion."""

from __future__ import annotations

import numpy as np
import pytest

from cnnslam.errors import KittiError
from cnnslam.geometry import inv_pose, make_pose, rpy_to_matrix
from cnnslam.io.convert import convert_kitti
from cnnslam.io.info import format_info, log_info
from cnnslam.io.kitti import (
    EARTH_RADIUS_M,
    KittiOdometryReader,
    KittiRawReader,
    cam_to_lidar,
    lidar_to_cam,
    parse_raw_stamp,
    read_calib,
    read_velodyne_bin,
)
from cnnslam.io.mcap import McapReader
from cnnslam.io.registry import open_log


def test_bin_with_bad_size_rejected(tmp_path):
    path = tmp_path / "000000.bin"
    path.write_bytes(b"\0" * 30)
    with pytest.raises(KittiError, match=r"000000.bin: 30 bytes, expected a multiple of 16"):
        read_velodyne_bin(path)


def test_calib_and_frame_conversions(kitti_seq00):
    calib = read_calib(kitti_seq00 / "calib.txt")
    Tr = calib["Tr"]
    assert Tr.shape == (4, 4) and calib["P2"].shape == (3, 4)
    assert Tr[0, 1] == pytest.approx(-0.9999672484946)
    rng = np.random.default_rng(0)
    T = np.stack(
        [make_pose(rpy_to_matrix(*rng.normal(size=3)), rng.normal(size=3)) for _ in range(3)]
    )
    np.testing.assert_allclose(lidar_to_cam(cam_to_lidar(T, Tr), Tr), T, atol=1e-12)
    np.testing.assert_allclose(cam_to_lidar(T, Tr), inv_pose(Tr) @ T @ Tr, atol=1e-8)


def test_partial_download_with_ground_truth_in_lidar_frame(kitti_seq00):
    r = KittiOdometryReader(kitti_seq00)
    assert len(r) == 2 and r.frame_indices == [0, 1] and len(r.stamps_ns) == 4541
    assert r.imu() is None
    scans = list(r)
    assert [s.stamp_ns for s in scans] == [0, 103_735_900]
    assert len(scans[0]) == 1994688 // 16 and scans[0].point_time is None
    assert scans[0].intensity.max() <= 1.0 and set(np.unique(scans[0].ring)) == set(range(64))
    gt = r.ground_truth()
    np.testing.assert_array_equal(gt.stamp_ns, [0, 103_735_900])
    np.testing.assert_allclose(gt.T[0], np.eye(4), atol=1e-6)
    t = gt.T[1, :3, 3]
    assert t[0] == pytest.approx(0.86, abs=0.02) and abs(t[1]) < 0.1 and abs(t[2]) < 0.1


def test_registry_and_info_on_kitti(kitti_seq00):
    assert isinstance(open_log(kitti_seq00), KittiOdometryReader)
    info = log_info(kitti_seq00)
    assert info["format"] == "kitti-odometry" and info["gt_topic"] == "ground_truth"
    assert info["points_per_scan"]["min"] == 1993680 // 16
    assert "Count: 2" in format_info(info)


def _write_bin(path, xyz):
    pts = np.zeros((len(xyz), 4), np.float32)
    pts[:, :3] = xyz
    pts[:, 3] = 0.5
    pts.tofile(path)


def _ring_points(n_rings=4, per_ring=90, z0=0.0):
    az = np.radians(np.tile(np.linspace(1, 359, per_ring), n_rings))
    el = np.radians(np.repeat(2.0 - 3.0 * np.arange(n_rings), per_ring))
    return np.stack([np.cos(az) * np.cos(el), np.sin(az) * np.cos(el), np.sin(el) + z0], 1) * 10


def _odometry_folder(tmp_path, n_scans=3):
    seq = tmp_path / "dataset" / "sequences" / "07"
    (seq / "velodyne").mkdir(parents=True)
    (tmp_path / "dataset" / "poses").mkdir()
    for k in range(n_scans):
        _write_bin(seq / "velodyne" / f"{k:06d}.bin", _ring_points())
    (seq / "times.txt").write_text("".join(f"{0.1 * k:e}\n" for k in range(5)))
    (seq / "calib.txt").write_text("Tr: 0 -1 0 0 0 0 -1 0 1 0 0 0\n")
    # Camera moving forward (camera z) 1 m a frame = LiDAR x.
    (tmp_path / "dataset" / "poses" / "07.txt").write_text(
        "".join(f"1 0 0 0 0 1 0 0 0 0 1 {k}\n" for k in range(5))
    )
    return seq


def test_convert_odometry_to_mcap(tmp_path):
    seq = _odometry_folder(tmp_path)
    calls = []
    out = convert_kitti(seq, tmp_path / "seq07.mcap", progress=lambda n, t: calls.append((n, t)))
    assert calls == [(1, 3), (2, 3), (3, 3)]
    r = McapReader(out)
    assert r.imu_topic is None and r.gt_topic == "/ground_truth"
    scans = list(r)
    want = list(KittiOdometryReader(seq))
    for a, b in zip(scans, want, strict=True):
        assert a.stamp_ns == b.stamp_ns
        np.testing.assert_array_equal(a.xyz, b.xyz)
        np.testing.assert_array_equal(a.ring, b.ring)
    np.testing.assert_array_equal(np.unique(scans[0].ring), [60, 61, 62, 63])
    gt = r.ground_truth()
    np.testing.assert_allclose(gt.T[:, :3, 3], [[0, 0, 0], [1, 0, 0], [2, 0, 0]], atol=1e-9)


def test_raw_stamp_parsing():
    assert parse_raw_stamp("2011-09-26 13:02:25.964389445") == 1317042145_964389445
    assert parse_raw_stamp("1970-01-01 00:00:01.5") == 1_500_000_000
    with pytest.raises(KittiError, match="expected 'YYYY-MM-DD HH:MM:SS"):
        parse_raw_stamp("yesterday", "oxts/timestamps.txt:3")


def _raw_drive(tmp_path, with_calib=True):
    date = tmp_path / "2011_09_26"
    drive = date / "2011_09_26_drive_0001_sync"
    (drive / "velodyne_points" / "data").mkdir(parents=True)
    (drive / "oxts" / "data").mkdir(parents=True)
    stamps = [f"2011-09-26 13:02:25.{k}00000000" for k in range(3)]
    (drive / "velodyne_points" / "timestamps.txt").write_text("\n".join(stamps) + "\n")
    (drive / "oxts" / "timestamps.txt").write_text("\n".join(stamps) + "\n")
    lat0, lon0 = 49.0, 8.4
    dlat = 1.0 / EARTH_RADIUS_M * 180 / np.pi  # 1 m north a frame
    for k in range(3):
        _write_bin(drive / "velodyne_points" / "data" / f"{k:010d}.bin", _ring_points())
        row = np.zeros(30)
        row[:6] = [lat0 + k * dlat, lon0, 110.0, 0.0, 0.0, np.pi / 2]  # heading north
        row[11:14] = [0.1 * k, 0.2, 9.81]
        row[17:20] = [0.01, 0.02, 0.03 * k]
        (drive / "oxts" / "data" / f"{k:010d}.txt").write_text(" ".join(map(str, row)) + "\n")
    if with_calib:
        (date / "calib_imu_to_velo.txt").write_text(
            "calib_time: 25-May-2012 16:47:16\nR: 1 0 0 0 1 0 0 0 1\nT: -0.81 0.32 -0.80\n"
        )
    return drive


def test_raw_drive_reader_imu_and_ground_truth(tmp_path):
    drive = _raw_drive(tmp_path)
    r = open_log(drive)
    assert isinstance(r, KittiRawReader) and len(r) == 3
    scans = list(r)
    assert [s.stamp_ns for s in scans] == [1317042145_000000000 + k * 100_000_000 for k in range(3)]
    imu = r.imu()
    np.testing.assert_allclose(imu.gyro[2], [0.01, 0.02, 0.06])
    np.testing.assert_allclose(imu.accel[1], [0.1, 0.2, 9.81])
    gt = r.ground_truth()
    np.testing.assert_allclose(gt.T[0], np.eye(4), atol=1e-9)
    # Heading north (yaw 90 deg) at 1 m a frame: forward (x) in the vehicle frame; the
    # Mercator scale cos(lat0) makes metres true at the first latitude. A pure translation
    # extrinsic keeps the motion along x.
    np.testing.assert_allclose(gt.T[2, :3, 3], [2, 0, 0], atol=1e-5)
    np.testing.assert_allclose(gt.T[2, :3, :3], np.eye(3), atol=1e-9)
    out = convert_kitti(drive, tmp_path / "raw.mcap")
    m = McapReader(out)
    assert m.imu_topic == "/imu/data" and len(m.imu()) == 3 and len(m) == 3


def test_raw_drive_without_calib_warns(tmp_path, caplog):
    r = KittiRawReader(_raw_drive(tmp_path, with_calib=False))
    assert r.ground_truth() is not None
    assert "no calib_imu_to_velo.txt" in caplog.text


def test_scan_without_stamp_rejected(tmp_path):
    seq = _odometry_folder(tmp_path, n_scans=1)
    _write_bin(seq / "velodyne" / "000009.bin", _ring_points())
    with pytest.raises(KittiError, match=r"000009.bin has no stamp; .*times.txt has 5 lines"):
        KittiOdometryReader(seq)


def test_convert_real_partial_sequence(kitti_seq00, tmp_path):
    out = convert_kitti(kitti_seq00, tmp_path / "00.mcap")
    r = McapReader(out)
    scans, want = list(r), list(KittiOdometryReader(kitti_seq00))
    assert len(scans) == 2
    for a, b in zip(scans, want, strict=True):
        assert a.stamp_ns == b.stamp_ns
        np.testing.assert_array_equal(a.xyz, b.xyz)
        np.testing.assert_array_equal(a.intensity, b.intensity)
        np.testing.assert_array_equal(a.ring, b.ring)
    gt = r.ground_truth()
    np.testing.assert_allclose(gt.T, KittiOdometryReader(kitti_seq00).ground_truth().T, atol=1e-9)
    info = log_info(out)
    assert [f["name"] for f in info["lidar_fields"]] == ["x", "y", "z", "intensity", "ring"]
