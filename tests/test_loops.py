# SPDX-License-Identifier: MIT
"""Loop closure with known answers: a square drive closed on its start, false loops refused."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from cnnslam import odometry
from cnnslam.config import load_config
from cnnslam.geometry import inv_pose, make_pose, rot_y, rot_z
from cnnslam.imu import ImuRotations
from cnnslam.io.trajectory import read_kitti_poses, write_kitti_poses
from cnnslam.lidar.encoding import Encoder
from cnnslam.loops import CSV_COLUMNS, LocalMap, Loop, LoopCloser, build_local_maps
from cnnslam.pipeline import Mapper
from cnnslam.simulation import simulate_log

YAW_DRIFT_DEG = 0.02  # per scan, added to the IMU rotation: 2.6 deg by the return, ~0.7 m off
IMU_BETWEEN = ImuRotations.between  # the true rotations, before any test adds its drift


def square_drive(side_m: float = 30.0, radius_m: float = 5.0, step_m: float = 0.8,
                 overrun_m: float = 15.0) -> np.ndarray:  # fmt: skip
    """KITTI camera-frame poses (x right, y down, z forward) once around a square of left turns
    with rounded corners, and on past the start."""
    straight, arc = side_m - 2 * radius_m, np.pi / 2 * radius_m
    n = int((4 * (straight + arc) + overrun_m) / step_m) + 1
    poses, T = [], np.eye(4)
    for k in range(n):
        poses.append(T)
        turning = (k * step_m) % (straight + arc) > straight
        # A left turn is a negative yaw about the camera's y (down) axis.
        T = T @ make_pose(rot_y(-step_m / radius_m if turning else 0.0), [0.0, 0.0, step_m])
    return np.stack(poses)


@pytest.fixture(scope="module")
def square(tmp_path_factory):
    """A VLP-16 log around an urban square (~125 m), back to its start, with its ground truth."""
    d = tmp_path_factory.mktemp("square")
    write_kitti_poses(d / "cam.txt", square_drive())
    log = d / "square.mcap"
    simulate_log(
        log, world="urban", sensor="vlp16", imu_grade="oxts-rt3003", trajectory=d / "cam.txt",
        seed=3, moving_objects=False,
    )  # fmt: skip
    return log, read_kitti_poses(d / "square.gt_kitti.txt")


class OracleTranslations:
    """A stand-in for CNN-t returning the true translations (the drift comes from the IMU)."""

    n_previous = 1

    def __init__(self, gt: np.ndarray):
        self.steps = [(inv_pose(a) @ b)[:3, 3] for a, b in zip(gt[:-1], gt[1:], strict=True)]
        self.n = 0

    def encoder(self):
        return Encoder(n_rings=16)

    def push(self, image):
        self.n += 1
        return None if self.n == 1 else (self.steps[self.n - 2], np.eye(3) * 0.02**2)


def _map(monkeypatch, log, gt, out, loops=None, graph=None):
    """cnnslam map on the CNN + IMU path with a heading drift: every IMU rotation turned by
    YAW_DRIFT_DEG, as an uncalibrated gyro bias would."""

    def drifting(self, t0_ns, t1_ns):
        r = IMU_BETWEEN(self, t0_ns, t1_ns)
        return None if r is None else (r[0] @ rot_z(np.radians(YAW_DRIFT_DEG)), r[1])

    monkeypatch.setattr(ImuRotations, "between", drifting)
    monkeypatch.setattr(odometry, "translation_model", lambda cfg: OracleTranslations(gt))
    monkeypatch.setattr(odometry, "translation_refiner", lambda cfg, first, *_: None)
    overrides = {"odometry": {"registration": False}, "loops": loops or {}, "graph": graph or {}}
    summary = Mapper(load_config(None, overrides), log, out).run()
    return summary, read_kitti_poses(out / "poses_kitti.txt")


@pytest.fixture(scope="module")
def without_loops(square, tmp_path_factory):
    """The drifting square mapped with loops.enabled: false: its folder and poses."""
    out = tmp_path_factory.mktemp("without_loops")
    with pytest.MonkeyPatch.context() as mp:
        _, poses = _map(mp, *square, out, {"enabled": False})
    return out, poses


def _rows(path) -> list[dict]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_a_square_drive_is_closed_on_its_start(square, without_loops, tmp_path, monkeypatch):
    log, gt = square
    off = without_loops[1]
    summary, on = _map(monkeypatch, log, gt, tmp_path / "on")
    end_off = np.linalg.norm(off[-1, :3, 3] - gt[-1, :3, 3])
    end_on = np.linalg.norm(on[-1, :3, 3] - gt[-1, :3, 3])
    assert end_off > 0.4  # the drift the loop has to take out
    assert end_on < 0.08  # a few centimetres: the heading is right again from the revisit on
    assert np.abs(on[:, :3, 3] - gt[:, :3, 3]).max() < 0.1  # and all the way round
    rows = _rows(tmp_path / "on" / "loops.csv")
    assert tuple(rows[0]) == CSV_COLUMNS
    assert summary.loops["candidates"] == len(rows)
    accepted = [r for r in rows if r["accepted"] == "1"]
    assert summary.loops["accepted"] == len(accepted) >= 1
    # The revisit: the first local map's frame (scan 0) joined to a scan near the end.
    assert any(r["scan_i"] == "0" and int(r["scan_j"]) > 0.8 * len(gt) for r in accepted)
    assert 0.5 < summary.loops["largest_correction_m"] < 1.5
    saved = json.loads((tmp_path / "on" / "summary.json").read_text())
    assert saved["loops"] == summary.loops


def test_a_false_candidate_is_refused_and_leaves_the_map_as_without_loops(
    square, without_loops, tmp_path, monkeypatch
):
    """A place recogniser fooled into matching the far corner with the start: the registration
    may align the two maps somehow, the drift budget refuses the jump, and the map is the one
    loops.enabled: false gives (which leaves no loops.csv and no summary entry)."""
    import map_closures.map_closures

    class Candidate:
        source_id, target_id, number_of_inliers, pose = 0, 3, 50, np.eye(4)

    class FooledDetector:
        def __init__(self, config):
            pass

        def get_closures(self, index, xyz):
            return [Candidate()] if index == 3 else []

    log, gt = square
    off_dir, off = without_loops
    monkeypatch.setattr(map_closures.map_closures, "MapClosures", FooledDetector)
    summary, fooled = _map(monkeypatch, log, gt, tmp_path / "fooled")
    rows = _rows(tmp_path / "fooled" / "loops.csv")
    assert len(rows) == 1 and rows[0]["accepted"] == "0"
    assert "off odometry" in rows[0]["reason"]  # the far corner is ~40 m from the start
    assert summary.loops == {
        "candidates": 1, "accepted": 0, "largest_correction_m": 0.0, "largest_correction_deg": 0.0,
    }  # fmt: skip
    np.testing.assert_array_equal(fooled, off)
    assert not (off_dir / "loops.csv").exists()
    assert json.loads((off_dir / "summary.json").read_text())["loops"] is None


def _street(period_m: float = 40.0, length_m: float = 200.0) -> np.ndarray:
    """Points of a straight street whose blocks repeat exactly every period_m along x."""
    rng = np.random.default_rng(0)
    one = [np.c_[rng.uniform(0, period_m, 4000), rng.uniform(-30, 30, 4000), np.zeros(4000)]]
    for y0 in (-15.0, 12.0):  # a facade with a recess, and a pole, on each side
        u = rng.uniform(0, 1, (3000, 2))
        one.append(np.c_[u[:, 0] * 24.0, np.full(3000, y0), u[:, 1] * 12.0])
        one.append(np.c_[6.0 + u[:1000, 0] * 4.0, np.full(1000, y0 + 1.5), u[:1000, 1] * 12.0])
        one.append(np.c_[np.full(300, 30.0), np.full(300, y0 * 0.6), rng.uniform(0, 6, 300)])
    block = np.concatenate(one)
    return np.concatenate([block + [x0, 0.0, 0.0] for x0 in np.arange(0, length_m, period_m)])


def test_alike_blocks_align_perfectly_and_the_drift_budget_refuses_them():
    """Two maps of the same-looking block 80 m apart register with full overlap; only the
    odometry, which says they are 80 m apart, tells the loop is false. The same maps with the
    odometry 0.3 m off are a true loop and accepted."""
    street = _street()
    closer = LoopCloser(num_threads=1)

    def local(index, x0):
        near = street[np.abs(street[:, 0] - x0 - 20.0) < 40.0] - [x0, 0.0, 0.0]
        q = np.round(near / 0.005).astype(np.int16)
        return LocalMap(index, first=int(x0), last=int(x0) + 20, quantized=q)

    ref, query = local(0, 40.0), local(4, 120.0)
    odometry_80m = make_pose(t=[80.0, 0.0, 0.0])
    false = closer.verify(Loop(0, 4, 40, 120, 30, 80.0), ref, query, np.eye(4), odometry_80m)
    assert not false.accepted and "off odometry" in false.reason
    # Registration alone would take it: the alike blocks fit to the millimetre.
    T, _, overlap = closer._register(ref.xyz, query.xyz, np.eye(4))
    assert overlap > 0.9 and np.linalg.norm(T[:3, 3]) < 0.05
    true = closer.verify(
        Loop(0, 4, 40, 120, 30, 80.0), ref, query, np.eye(4), make_pose(t=[0.3, 0.0, 0.0])
    )
    assert true.accepted and true.reason == "accepted"
    assert abs(true.correction_m - 0.3) < 0.05
    # No direction sharper than the floors (1e-4 m, 1e-4 deg): the map pair's Hessian is scaled.
    info = true.information
    assert np.linalg.eigvalsh(info[3:, 3:]).max() <= 1.001 / 1e-4**2
    assert np.linalg.eigvalsh(info[:3, :3]).max() <= 1.001 / np.radians(1e-4) ** 2


def test_local_maps_cut_the_path_and_sit_in_their_first_scan():
    """A straight 100 m drive of 1 m steps in 20 m maps: each map starts where the last ended,
    and a point fixed in the world lands in every map at its place in that map's frame."""
    poses = np.stack([make_pose(t=[float(k), 0.0, 0.0]) for k in range(101)])
    wall = np.array([[50.0, 5.0, 1.0]])
    sweeps = ((k, wall - poses[k, :3, 3], None) for k in range(101))
    maps = build_local_maps(sweeps, poses, distance_m=20.0, voxel_m=0.5)
    assert [(m.first, m.last) for m in maps] == [
        (0, 20), (21, 41), (42, 62), (63, 83), (84, 100),
    ]  # fmt: skip
    for m in maps:
        np.testing.assert_allclose(m.xyz, wall - [m.first, 0.0, 0.0], atol=0.005)


def test_incremental_mode_closes_the_loop_too(square, tmp_path, monkeypatch):
    """iSAM2 takes the loop factors with its next update, and the batch polish that follows
    lands where batch mode does."""
    log, gt = square
    summary, on = _map(monkeypatch, log, gt, tmp_path, graph={"mode": "incremental"})
    assert summary.loops["accepted"] >= 1
    assert np.linalg.norm(on[-1, :3, 3] - gt[-1, :3, 3]) < 0.08
