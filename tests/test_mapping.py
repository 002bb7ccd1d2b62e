# SPDX-License-Identifier: MIT
"""Deskewing with constant velocity and the bounded voxel map."""

import logging

import numpy as np

from cnnslam.geometry import interpolate_pose, inv_pose, make_pose, rot_z, transform_points
from cnnslam.mapping import ScanStore, VoxelMap, deskew, first_per_voxel, thin_scan, voxel_keys


def test_deskew_recovers_static_scan():
    rng = np.random.default_rng(0)
    static = rng.uniform(-30, 30, (2000, 3))  # the world, in the sensor frame at the stamp
    t = rng.uniform(-0.1, 0.0, 2000)  # the sweep ends at the stamp
    T_rel = make_pose(rot_z(0.05), np.array([1.5, 0.1, 0.0]))  # one scan period of motion
    measured = np.empty_like(static)
    for k in range(len(t)):
        T_t = interpolate_pose(np.eye(4), T_rel, t[k] / 0.1)  # sensor pose at t[k]
        measured[k] = transform_points(inv_pose(T_t), static[k : k + 1])[0]
    assert np.abs(measured - static).max() > 0.5
    np.testing.assert_allclose(deskew(measured, t, T_rel, 0.1), static, atol=1e-9)
    twist = np.concatenate([[0, 0, 0.5], [15.0, 1.0, 0.0]])  # the same motion as a twist
    np.testing.assert_allclose(deskew(measured, t, twist), static, atol=1e-9)


def test_voxel_map_dedups_ranges_and_poses():
    m = VoxelMap(voxel_size_m=1.0, min_range_m=2.0, max_range_m=80.0)
    pts = np.array([[10.2, 0.3, 0.1], [10.7, 0.6, 0.9], [1.0, 0.0, 0.0], [90.0, 0, 0]], np.float32)
    m.add_scan(pts, np.array([0.1, 0.2, 0.3, 0.4]), np.eye(4))
    assert len(m) == 1  # two in one voxel, one too close, one too far
    m.add_scan(pts, None, make_pose(t=np.array([0.0, 5.0, 0.0])))
    m.add_scan(pts, None, np.eye(4))  # seen again: the first point stays
    xyz, inten = m.points()
    assert len(m) == 2 and xyz.dtype == np.float32 and inten.dtype == np.float32
    first = np.flatnonzero(np.isclose(xyz[:, 1], 0.3))
    assert len(first) == 1 and inten[first[0]] == np.float32(0.1)


def test_voxel_map_respects_max_points(caplog):
    rng = np.random.default_rng(0)
    m = VoxelMap(voxel_size_m=0.5, max_points=1000, min_range_m=0.0)
    with caplog.at_level(logging.WARNING):
        for _ in range(5):
            m.add_scan(rng.uniform(-20, 20, (3000, 3)), None, np.eye(4))
        assert len(m) == 1000
    assert sum("full" in r.message for r in caplog.records) == 1


def test_thin_scan_keeps_the_first_point_per_voxel_in_sensor_order():
    pts = np.array(
        [[10.2, 0.3, 0.1], [0.5, 0, 0], [10.7, 0.6, 0.9], [-5.5, 2.2, 0.1], [10.1, 0.1, 0.2],
         [-5.2, 2.4, 0.3], [85.0, 0, 0]], np.float32,
    )  # fmt: skip
    inten = np.arange(7, dtype=np.float32)
    xyz, i = thin_scan(pts, inten, 1.0, 2.0, 80.0)
    np.testing.assert_array_equal(i, [0, 3])  # too near, too far, and two repeats dropped
    np.testing.assert_array_equal(xyz, pts[[0, 3]])
    assert thin_scan(pts, None, 1.0, 2.0, 80.0)[1].tolist() == [0.0, 0.0]
    # A point just inside the gate after one just outside it, in the same voxel, is kept.
    edge = np.array([[1.9, 0.1, 0.1], [2.1, 0.1, 0.1]], np.float32)
    assert thin_scan(edge, None, 1.0, 2.0, 80.0)[0].tolist() == [edge[1].tolist()]


def test_thin_scan_fast_keys_agree_with_the_general_ones():
    rng = np.random.default_rng(5)
    pts = rng.uniform(-90, 90, (20000, 3)).astype(np.float32)
    pts[::2] = pts[1::2] + 0.01  # neighbours in one voxel
    fast = thin_scan(pts, None, 0.5, 2.0, 80.0)[0]  # 31-bit keys
    r = np.linalg.norm(pts, axis=1)
    gated = np.flatnonzero((r >= 2.0) & (r <= 80.0))
    _, first = first_per_voxel(voxel_keys(pts[gated], 0.5))
    assert len(fast) > 1000
    np.testing.assert_array_equal(fast, pts[gated[np.sort(first)]])
    coarse = thin_scan(pts, None, 0.05, 2.0, 80.0)[0]  # too fine for 31 bits: the general path
    assert len(coarse) > len(fast)


def test_scan_store_round_trip_within_quantisation(tmp_path):
    rng = np.random.default_rng(3)
    store = ScanStore(tmp_path, max_range_m=80.0)
    scans = [rng.uniform(-80, 80, (n, 3)).astype(np.float32) for n in (5, 0, 1000)]
    for k, xyz in enumerate(scans):
        store.append(10 + k, xyz, rng.uniform(0, 1, len(xyz)))
    assert list(tmp_path.iterdir()) == []  # the temporary file has no name
    got = list(store)
    assert [g[0] for g in got] == [10, 11, 12] and len(store) == 3
    for (_, xyz, inten), ref in zip(got, scans, strict=True):
        assert xyz.shape == ref.shape and xyz.dtype == np.float32 and inten.shape == (len(ref),)
        assert np.abs(xyz - ref).max(initial=0) <= 0.0025 + 1e-6  # half a 5 mm step
    store.close()
