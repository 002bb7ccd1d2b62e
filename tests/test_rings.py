# SPDX-License-Identifier: MIT
"""Ring recovery: real KITTI HDL-64E scans, synthetic sweeps with jitter, beam tables."""

from __future__ import annotations

import numpy as np
import pytest

from cnnslam.io.kitti import read_velodyne_bin
from cnnslam.lidar.rings import elevation_deg, kitti_rings_from_order, rings_from_elevation


@pytest.mark.parametrize("name", ["000000.bin", "000001.bin"])
def test_real_kitti_scan_has_64_rings_ordered_by_elevation(kitti_seq00, name):
    xyz, _ = read_velodyne_bin(kitti_seq00 / "velodyne" / name)
    ring = kitti_rings_from_order(xyz)
    assert ring.dtype == np.int16 and ring.shape == (len(xyz),)
    assert np.array_equal(np.unique(ring), np.arange(64))
    elev = elevation_deg(xyz)
    med = np.array([np.median(elev[ring == r]) for r in range(64)])
    assert np.all(np.diff(med) > 0), "median elevation must rise with the ring index"
    # HDL-64E spans about -24.8 .. +2 deg.
    assert -26 < med[0] < -22 and 0 < med[63] < 3
    assert np.all(np.diff(ring.astype(int)) <= 0)  # file order runs from the top beam down


def _sweeps(n_rings=4, per_ring=360, jitter_deg=0.0, seed=0):
    rng = np.random.default_rng(seed)
    az, el = [], []
    for r in range(n_rings):  # top beam first, as KITTI stores it
        a = np.linspace(0.2, 359.8, per_ring) + rng.normal(scale=jitter_deg, size=per_ring)
        az.append(a)
        el.append(np.full(per_ring, 2.0 - 3.0 * r))
    az, el = np.radians(np.concatenate(az)), np.radians(np.concatenate(el))
    return np.stack([np.cos(az) * np.cos(el), np.sin(az) * np.cos(el), np.sin(el)], 1) * 10


def test_jitter_across_the_wrap_does_not_split_rings():
    xyz = _sweeps(jitter_deg=0.5, seed=4)  # points near 0/360 jump back and forth over the cut
    ring = kitti_rings_from_order(xyz, num_rings=4)
    counts = np.bincount(ring, minlength=4)
    # A point that jitters over the cut may join the neighbouring sweep; never a new ring.
    assert np.all(np.abs(counts - 360) <= 2), counts
    assert set(np.unique(ring)) == {0, 1, 2, 3}
    assert np.all(np.diff(ring.astype(int)) <= 0)


def test_clean_sweeps_recover_exact_rings():
    ring = kitti_rings_from_order(_sweeps(), num_rings=4)
    np.testing.assert_array_equal(ring, np.repeat([3, 2, 1, 0], 360))
    assert kitti_rings_from_order(np.zeros((0, 3))).shape == (0,)


def test_rings_from_elevation_picks_nearest_beam():
    table = [2.0, -1.0, -4.0, -7.0]  # unsorted input: ring 0 is still the lowest beam
    xyz = _sweeps(per_ring=10)
    ring = rings_from_elevation(xyz, table)
    np.testing.assert_array_equal(ring, np.repeat([3, 2, 1, 0], 10))
    tilted = xyz.copy()
    tilted[:, 2] += 0.2  # ~1.1 deg up: still nearer to the same beams (3 deg apart)
    np.testing.assert_array_equal(rings_from_elevation(tilted, table), ring)
