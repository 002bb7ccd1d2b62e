# SPDX-License-Identifier: MIT
"""Loop closure with known answers: square drives closed on their revisits, false loops refused."""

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
from cnnslam.loops import (
    CSV_COLUMNS,
    LocalMap,
    Loop,
    LoopCloser,
    build_local_maps,
    correction,
    local_map_count,
)
from cnnslam.pipeline import Mapper
from cnnslam.simulation import simulate_log

YAW_DRIFT_DEG = 0.02  # per scan, added to the IMU rotation: 2.6 deg by the return, ~0.7 m off
IMU_BETWEEN = ImuRotations.between  # the true rotations, before any test adds its drift


def square_drive(side_m: float = 30.0, radius_m: float = 5.0, step_m: float = 0.8,
                 overrun_m: float = 15.0, laps: int = 1) -> np.ndarray:  # fmt: skip
    """KITTI camera-frame poses (x right, y down, z forward) laps times around a square of left
    turns with rounded corners, and on past the start."""
    straight, arc = side_m - 2 * radius_m, np.pi / 2 * radius_m
    n = int((laps * 4 * (straight + arc) + overrun_m) / step_m) + 1
    poses, T = [], np.eye(4)
    for k in range(n):
        poses.append(T)
        turning = (k * step_m) % (straight + arc) > straight
        # A left turn is a negative yaw about the camera's y (down) axis.
        T = T @ make_pose(rot_y(-step_m / radius_m if turning else 0.0), [0.0, 0.0, step_m])
    return np.stack(poses)


def _square_log(d, laps: int):
    """A VLP-16 log laps times around an urban square (~125 m a lap), with its ground truth."""
    write_kitti_poses(d / "cam.txt", square_drive(laps=laps))
    log = d / "square.mcap"
    simulate_log(
        log, world="urban", sensor="vlp16", imu_grade="oxts-rt3003", trajectory=d / "cam.txt",
        seed=3, moving_objects=False,
    )  # fmt: skip
    return log, read_kitti_poses(d / "square.gt_kitti.txt")


@pytest.fixture(scope="module")
def square(tmp_path_factory):
    """Once around the square, back to its start."""
    return _square_log(tmp_path_factory.mktemp("square"), laps=1)


@pytest.fixture(scope="module")
def two_laps(tmp_path_factory):
    """Twice around the square: every place of the second lap is a revisit."""
    return _square_log(tmp_path_factory.mktemp("two_laps"), laps=2)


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


def _map(monkeypatch, log, gt, out, loops=None, graph=None, yaw_drift_deg=YAW_DRIFT_DEG):
    """cnnslam map on the CNN + IMU path with a heading drift: every IMU rotation turned by
    yaw_drift_deg, as an uncalibrated gyro bias would."""

    def drifting(self, t0_ns, t1_ns):
        r = IMU_BETWEEN(self, t0_ns, t1_ns)
        return None if r is None else (r[0] @ rot_z(np.radians(yaw_drift_deg)), r[1])

    monkeypatch.setattr(ImuRotations, "between", drifting)
    monkeypatch.setattr(
        odometry, "translation_model", lambda cfg, rings=None: OracleTranslations(gt)
    )
    monkeypatch.setattr(odometry, "translation_refiner", lambda cfg, first, *_: None)
    # Rotation factors: the drift added to them is what the loop bends back (ImuFactors would
    # read the undrifted gyro).
    graph = {"imu_mode": "rotation", **(graph or {})}
    overrides = {"odometry": {"registration": False}, "loops": loops or {}, "graph": graph}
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


class Candidate:
    """MapClosures' answer for a query of the far corner (local map 3): the start (map 0)."""

    source_id, target_id, number_of_inliers, pose = 0, 3, 50, np.eye(4)


class FooledDetector:
    """A place recogniser that takes the square's far corner for its start."""

    def __init__(self, config):
        pass

    def get_closures(self, index, xyz):
        return [Candidate()] if index == 3 else []


def test_a_false_candidate_is_refused_and_leaves_the_map_as_without_loops(
    square, without_loops, tmp_path, monkeypatch
):
    """A place recogniser fooled into matching the far corner with the start: the registration
    may align the two maps somehow, the drift budget refuses the jump, and the map is the one
    loops.enabled: false gives (which leaves no loops.csv and no summary entry)."""
    import map_closures.map_closures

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


def test_a_false_loop_past_verification_is_refused_where_the_kernel_alone_bends_the_map(
    square, without_loops, tmp_path, monkeypatch
):
    """The far corner taken for the start by the place recogniser and the registration both:
    the loop reaches the consistency check verified, with the sharpest information a loop may
    have (the min_sigma floors). The check refuses it and the map is the one without loops; let
    through to the graph, its Huber kernel alone leaves the map bent by tens of metres."""
    import map_closures.map_closures

    def fooled_verify(self, loop, ref, query, guess, odometry):
        loop.overlap, loop.accepted, loop.reason = 0.9, True, "accepted"
        loop.T = np.eye(4)  # the far corner's frame on the start's
        loop.information = np.diag([np.radians(1e-4) ** -2] * 3 + [1e-4**-2] * 3)
        return loop

    log, gt = square
    off = without_loops[1]
    monkeypatch.setattr(map_closures.map_closures, "MapClosures", FooledDetector)
    monkeypatch.setattr(LoopCloser, "verify", fooled_verify)
    summary, checked = _map(monkeypatch, log, gt, tmp_path / "checked")
    rows = _rows(tmp_path / "checked" / "loops.csv")
    assert len(rows) == 1 and rows[0]["accepted"] == "0"
    assert "over drift budget" in rows[0]["reason"]
    assert float(rows[0]["correction_m"]) > 30.0  # the corner is ~40 m from the start
    np.testing.assert_array_equal(checked, off)

    monkeypatch.setattr(LoopCloser, "check_consistency", lambda self, loops, poses: loops)
    summary, bent = _map(monkeypatch, log, gt, tmp_path / "bent")
    assert summary.loops["accepted"] == 1
    assert np.linalg.norm(bent[:, :3, 3] - off[:, :3, 3], axis=1).max() > 10.0


def test_a_drive_with_several_true_loops_gets_consistent_corrections(
    two_laps, tmp_path, monkeypatch
):
    """Twice around the square with half the heading drift (0.01 deg a scan, within the
    drift budget to the end): the second lap meets the first at every place, each loop
    measures the drift between its ends, they all agree (none refused as inconsistent), and
    the map they correct is the true one all the way round both laps."""
    log, gt = two_laps
    _, off = _map(monkeypatch, log, gt, tmp_path / "off", {"enabled": False}, yaw_drift_deg=0.01)
    # MapClosures' own descriptor threshold: more places found (13 here, 8 at the default)
    many = {"hamming_distance_threshold": 50}
    summary, on = _map(monkeypatch, log, gt, tmp_path / "on", many, yaw_drift_deg=0.01)
    assert np.linalg.norm(off[-1, :3, 3] - gt[-1, :3, 3]) > 0.5  # two laps of heading drift
    rows = _rows(tmp_path / "on" / "loops.csv")
    accepted = [r for r in rows if r["accepted"] == "1"]
    assert len(accepted) >= 10
    assert not any(r["reason"].startswith("inconsistent") for r in rows)
    for r in accepted:
        i, j = int(r["scan_i"]), int(r["scan_j"])
        # Its correction is the drift the odometry had between its ends ...
        true_m, _ = correction(inv_pose(off[i]) @ off[j], inv_pose(gt[i]) @ gt[j])
        assert abs(float(r["correction_m"]) - true_m) < 0.05
        # ... and the corrected map holds both ends where they truly are.
        got_m, got_deg = correction(inv_pose(on[i]) @ on[j], inv_pose(gt[i]) @ gt[j])
        assert got_m < 0.12 and got_deg < 0.2
    assert np.abs(on[:, :3, 3] - gt[:, :3, 3]).max() < 0.1
    assert np.linalg.norm(on[-1, :3, 3] - gt[-1, :3, 3]) < 0.05


def _laps(n_laps: int = 2, side: int = 100, yaw_drift_deg: float = 0.0) -> np.ndarray:
    """Poses of 1 m steps around a square of side m, n_laps times, each step turned by
    yaw_drift_deg more than the true one (a heading drift)."""
    T, poses = np.eye(4), []
    for k in range(4 * side * n_laps + 1):
        poses.append(T)
        turn = np.pi / 2 if k % side == side - 1 else 0.0
        T = T @ make_pose(rot_z(turn + np.radians(yaw_drift_deg)), [1.0, 0.0, 0.0])
    return np.stack(poses)


def _true_loop(gt: np.ndarray, i: int, j: int, offset_m: float = 0.0) -> Loop:
    """A verified loop between scans i and j as a perfect registration reads it from the true
    poses, its translation off by offset_m along x."""
    lp = Loop(0, 1, i, j, 30, float(j - i), accepted=True, reason="accepted")
    lp.T = inv_pose(gt[i]) @ gt[j] @ make_pose(t=[offset_m, 0.0, 0.0])
    lp.information = np.eye(6) * 1e6
    return lp


def test_the_loops_that_agree_are_kept_and_a_false_one_within_the_drift_budget_is_refused():
    """Two laps of a 400 m square with 0.01 deg of heading drift a metre: the second lap's
    loops onto the first each correct ~4 m and 4 deg, within one lap's budget of 13 m and
    6 deg; a loop that reads 4 m off the truth is as plausible alone, but its cycles with the
    two true loops beside it are 4 m open over 50 m of odometry (budget 2.5 m), so it is the
    one refused."""
    gt, odometry = _laps(), _laps(yaw_drift_deg=0.01)
    closer = LoopCloser()
    js = range(420, 800, 50)
    loops = [_true_loop(gt, j - 400, j) for j in js]
    false = _true_loop(gt, 145, 545, offset_m=4.0)
    checked = closer.check_consistency([*loops, false], odometry)
    assert checked[-1] is false and not false.accepted and false.information is None
    assert false.reason.startswith("inconsistent with loops")
    assert all(lp.accepted and lp.reason == "accepted" for lp in loops)
    # Alone, the false loop is within the drift budget: only the other loops tell it is false.
    alone = closer.check_consistency([_true_loop(gt, 145, 545, offset_m=4.0)], odometry)
    assert alone[0].accepted and alone[0].reason == "accepted"


def test_two_loops_that_disagree_are_both_refused_and_a_far_correction_alone_too():
    """Two loops on the same two stretches of road that contradict each other: nothing tells
    which is true, so neither is kept; and a loop that moves its end 40 m from the odometry
    after 300 m of path is refused whatever else agrees with it."""
    gt = _laps()
    closer = LoopCloser()
    a, b = _true_loop(gt, 20, 420), _true_loop(gt, 40, 440, offset_m=5.0)
    closer.check_consistency([a, b], gt)
    assert not a.accepted and not b.accepted
    assert a.reason.startswith("inconsistent") and b.reason.startswith("inconsistent")
    far = _true_loop(gt, 0, 300, offset_m=40.0)
    closer.check_consistency([far], gt)
    assert not far.accepted and "over drift budget" in far.reason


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


def test_the_count_of_local_maps_is_known_from_the_poses_alone():
    for n in (1, 2, 20, 21, 22, 80, 101, 150):
        poses = np.stack([make_pose(t=[float(k), 0.0, 0.0]) for k in range(n)])
        sweeps = ((k, np.zeros((1, 3)), None) for k in range(n))
        assert local_map_count(poses, 20.0) == len(build_local_maps(sweeps, poses, 20.0, 0.5))


def test_map_closures_never_proposes_the_three_maps_before_the_query():
    """The rule that lets a drive of at most four local maps skip the search (LoopCloser.close):
    one place seen five times is first proposed to the fifth map, against the first."""
    from map_closures.config import MapClosuresConfig
    from map_closures.map_closures import MapClosures

    rng = np.random.default_rng(0)
    ground = rng.uniform([-40, -40, -1.7], [40, 40, -1.6], (20000, 3))
    boxes = []
    for _ in range(60):
        c, half = rng.uniform(-35, 35, 2), rng.uniform(1, 4, 2)
        lo, hi = [*(c - half), -1.6], [*(c + half), 3.0]
        boxes.append(rng.uniform(lo, hi, (800, 3)))
    place = np.concatenate([ground, *boxes])
    detector = MapClosures(MapClosuresConfig())
    found = [[c.source_id for c in detector.get_closures(q, place)] for q in range(6)]
    assert found == [[], [], [], [], [0], [0, 1]]


def test_a_drive_too_short_to_return_skips_the_search(monkeypatch):
    """Four local maps of path: no local maps built, no candidates."""

    def never(*args):
        raise AssertionError("local maps built for a drive that cannot return")

    monkeypatch.setattr("cnnslam.loops.build_local_maps", never)
    poses = np.stack([make_pose(t=[float(k), 0.0, 0.0]) for k in range(80)])  # 79 m: 4 maps
    assert local_map_count(poses, 20.0) == 4
    cfg = load_config(None).loops
    from cnnslam.loops import loop_closer

    assert loop_closer(cfg).close(iter(()), poses) == []
    longer = np.stack([make_pose(t=[float(k), 0.0, 0.0]) for k in range(90)])  # 5 maps
    with pytest.raises(AssertionError, match="cannot return"):
        loop_closer(cfg).close(iter(()), longer)


def test_incremental_mode_closes_the_loop_too(square, tmp_path, monkeypatch):
    """iSAM2 takes the loop factors with its next update, and the batch polish that follows
    lands where batch mode does."""
    log, gt = square
    summary, on = _map(monkeypatch, log, gt, tmp_path, graph={"mode": "incremental"})
    assert summary.loops["accepted"] >= 1
    assert np.linalg.norm(on[-1, :3, 3] - gt[-1, :3, 3]) < 0.08
