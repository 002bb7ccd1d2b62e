# SPDX-License-Identifier: MIT
"""Ring recovery: real KITTI HDL-64E scans, synthetic sweeps with jitter, beam tables, and
RingFiller's choice for logs without a ring field (simulated VLP-16/32C, OS1-64, real KITTI)."""

from __future__ import annotations

import numpy as np
import pytest

from cnnslam.errors import InputError
from cnnslam.io.kitti import read_velodyne_bin
from cnnslam.lidar.rings import (
    RingFiller,
    elevation_deg,
    kitti_rings_from_order,
    rings_from_elevation,
)
from cnnslam.lidar.sensors import get_sensor
from cnnslam.simulation.lidar import LidarSimulator
from cnnslam.simulation.motion import Trajectory
from cnnslam.simulation.world import World
from cnnslam.types import Scan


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


# -- RingFiller: logs without a ring field ---------------------------------------------------


def _simulated_scans(sensor: str, times_s=(1.0,)) -> list:
    """Sweeps of a simulated urban drive at 5 m/s, with their true rings."""
    t = np.arange(0.0, 2.0, 0.1)
    T = np.tile(np.eye(4), (len(t), 1, 1))
    T[:, 0, 3], T[:, 2, 3] = 5.0 * t, 1.73
    traj = Trajectory(T, 0.1)
    lidar = LidarSimulator(get_sensor(sensor), World("urban", traj.path(1.0, 1.73), seed=2))
    rng = np.random.default_rng(2)
    return [lidar.scan(traj, t_s, int(t_s * 1e9), rng) for t_s in times_s]


@pytest.mark.parametrize("sensor", ["vlp16", "vlp32c", "os1-64"])
def test_rings_recovered_from_elevation_without_a_ring_field(sensor):
    scan, later = _simulated_scans(sensor, (1.0, 1.5))
    truth = scan.ring.copy()
    scan.ring = None
    filler = RingFiller()  # no sensor named
    filler(scan)
    assert filler.method == f"elevations of the {sensor} beam table"
    assert filler.n_rings == get_sensor(sensor).rings
    assert scan.ring.dtype == np.int16 and scan.ring.shape == truth.shape
    assert np.mean(scan.ring == truth) >= 0.99
    # The decision holds for the next scans of the log
    truth, later.ring = later.ring.copy(), None
    assert np.mean(filler(later).ring == truth) >= 0.99


@pytest.mark.parametrize("name", ["000000.bin", "000001.bin"])
def test_kitti_scan_is_recognised_by_its_point_order(kitti_seq00, name):
    xyz, reflectance = read_velodyne_bin(kitti_seq00 / "velodyne" / name)
    filler = RingFiller()  # no sensor named, no ring field: the first scan of a log decides
    scan = filler(Scan(stamp_ns=0, xyz=xyz, intensity=reflectance))
    assert filler.method == "KITTI point order" and filler.n_rings == 64
    np.testing.assert_array_equal(scan.ring, kitti_rings_from_order(xyz))
    assert np.array_equal(np.unique(scan.ring), np.arange(64))


def test_ring_field_is_kept():
    xyz = _sweeps(per_ring=100)
    ring = np.repeat(np.arange(4, dtype=np.int16)[::-1], 100)
    scan = Scan(stamp_ns=0, xyz=xyz, intensity=np.zeros(len(xyz), np.float32), ring=ring)
    filler = RingFiller()
    assert filler(scan).ring is ring
    assert filler.method == "ring field" and filler.n_rings == 4


def test_cloud_that_fits_no_beam_table_names_input_sensor():
    rng = np.random.default_rng(0)
    xyz = rng.uniform([-50, -50, -5], [50, 50, 5], size=(20_000, 3)).astype(np.float32)
    scan = Scan(stamp_ns=0, xyz=xyz, intensity=np.zeros(len(xyz), np.float32))
    with pytest.raises(InputError, match=r"input\.sensor"):
        RingFiller()(scan)
