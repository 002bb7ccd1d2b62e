# SPDX-License-Identifier: MIT
"""Simulator: IMU consistency, motion distortion, determinism, option checks, ground truth."""

import hashlib
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader

from cnnslam.errors import SimulationError
from cnnslam.geometry import inv_pose, rotation_angle
from cnnslam.io.mcap import McapReader
from cnnslam.io.trajectory import read_kitti_poses
from cnnslam.lidar.sensors import get_sensor
from cnnslam.simulation import simulate_log
from cnnslam.simulation.dataset import build_dataset
from cnnslam.simulation.imu import IMU_GRADES, ImuSimulator, get_imu_grade
from cnnslam.simulation.lidar import LidarSimulator
from cnnslam.simulation.motion import (
    KITTI_TR_00_02,
    Trajectory,
    car_trajectory,
    kitti_trajectory,
    so3_exp_batch,
)
from cnnslam.simulation.world import World

KITTI_POSES = Path(__file__).resolve().parents[1].parent / "shared/data/kitti_odometry/poses/00.txt"


def _straight(speed_mps: float, seconds: float = 3.0) -> Trajectory:
    t = np.arange(0.0, seconds, 0.1)
    T = np.tile(np.eye(4), (len(t), 1, 1))
    T[:, 0, 3], T[:, 2, 3] = speed_mps * t, 1.73
    return Trajectory(T, 0.1)


def _sha(path) -> str:
    return hashlib.sha256(open(path, "rb").read()).hexdigest()


def test_perfect_gyro_integrates_to_the_relative_rotation():
    traj = car_trajectory(12.0, seed=3)
    imu = ImuSimulator(IMU_GRADES["perfect"], 100.0)
    for t0 in (4.0, 8.0):
        t = t0 + np.arange(101) / 100.0
        s = imu.sample(traj, t, np.round(t * 1e9).astype(np.int64))
        mid = 0.5 * (s.gyro[1:] + s.gyro[:-1]) * 0.01  # trapezoid per step, then exp
        R = np.eye(3)
        for A in so3_exp_batch(mid):
            R = R @ A
        R_ref = traj.pose(t[0])[:3, :3].T @ traj.pose(t[-1])[:3, :3]
        assert rotation_angle(R.T @ R_ref) < 1e-3


def test_accelerometer_at_rest_reads_plus_g_on_z():
    s = ImuSimulator(get_imu_grade("perfect")).sample(
        _straight(0.0), np.arange(10) / 100, np.arange(10)
    )
    assert np.allclose(s.accel, [0.0, 0.0, 9.80665], atol=1e-9)
    assert np.allclose(s.gyro, 0.0, atol=1e-12)
    noisy = ImuSimulator(get_imu_grade("mems"), rng=np.random.default_rng(0))
    a = noisy.sample(_straight(0.0), np.arange(100) / 100, np.arange(100)).accel
    assert abs(a[:, 2].mean() - 9.80665) < 0.5 and a[:, 2].std() > 0.01


def test_unknown_imu_grade_names_the_valid_ones():
    with pytest.raises(SimulationError, match="oxts-rt3003.*mems.*perfect"):
        get_imu_grade("tactical")


def test_motion_distortion_is_present_at_20_mps():
    traj = _straight(20.0)
    world = World("urban", traj.path(1.0, 1.73), seed=0)
    sensor = get_sensor("vlp16")
    rng = np.random.default_rng(0)
    moving = LidarSimulator(sensor, world, distortion=True, noise=False).scan(traj, 1.5, 0, rng)
    static = LidarSimulator(sensor, world, distortion=False, noise=False).scan(traj, 1.5, 0, rng)
    assert moving.point_time.min() >= -0.05 and moving.point_time.max() <= 0.05
    assert moving.point_time.min() < -0.04 and moving.point_time.max() > 0.04
    assert np.all(static.point_time == 0)
    # Same beams, different ranges: between the start and the end of the sweep the car moves 2 m.
    a, b = _by_beam(moving, sensor), _by_beam(static, sensor)
    common = sorted(set(a) & set(b))
    diffs = np.array([np.linalg.norm(a[k] - b[k]) for k in common])
    assert len(common) > 1000 and np.percentile(diffs, 90) > 0.3
    front = [np.linalg.norm(a[k] - b[k]) for k in common if abs(k[1] * 0.2) < 2.0]
    assert np.median(front) < 0.05  # at the stamp (facing forward) both casts agree


def _by_beam(scan, sensor):
    col = np.round(np.degrees(np.arctan2(scan.xyz[:, 1], scan.xyz[:, 0])) / sensor.azimuth_step_deg)
    return {(int(r), int(c)): p for r, c, p in zip(scan.ring, col, scan.xyz, strict=True)}


def test_hdl64e_scan_looks_like_kitti():
    traj = _straight(10.0)
    world = World("urban", traj.path(1.0, 1.73), seed=1)
    scan = LidarSimulator(get_sensor("hdl64e"), world).scan(traj, 1.0, 7, np.random.default_rng(1))
    assert scan.xyz.dtype == np.float32 and scan.ring.dtype == np.int16
    assert scan.intensity.dtype == np.float32 and scan.point_time.dtype == np.float32
    assert 70_000 < len(scan) < 131_000
    assert 0.0 <= scan.intensity.min() and scan.intensity.max() <= 1.0
    assert set(np.unique(scan.ring)) <= set(range(64)) and scan.stamp_ns == 7


def test_same_seed_same_bytes_and_ground_truth_matches(tmp_path):
    a = simulate_log(tmp_path / "a.mcap", sensor="vlp16", seconds=0.5, seed=4)
    b = simulate_log(tmp_path / "b.mcap", sensor="vlp16", seconds=0.5, seed=4)
    c = simulate_log(tmp_path / "c.mcap", sensor="vlp16", seconds=0.5, seed=5)
    assert _sha(tmp_path / "a.mcap") == _sha(tmp_path / "b.mcap") != _sha(tmp_path / "c.mcap")
    assert _sha(tmp_path / "a.gt_kitti.txt") == _sha(tmp_path / "b.gt_kitti.txt")
    assert a == {**b, "path": a["path"], "ground_truth": a["ground_truth"]} and c["scans"] == 5
    gt = read_kitti_poses(tmp_path / "a.gt_kitti.txt")
    reader = McapReader(tmp_path / "a.mcap")
    poses = reader.ground_truth()
    scans = list(reader)
    assert len(gt) == len(poses) == len(scans) == 5
    assert np.allclose(inv_pose(poses.T[0]) @ poses.T, gt, atol=1e-6)
    assert [s.stamp_ns for s in scans] == list(poses.stamp_ns)
    assert scans[0].stamp_ns == 1_600_000_000 * 10**9
    imu = reader.imu()
    assert len(imu) == 51 and np.all(np.diff(imu.stamp_ns) == 10_000_000)
    with open(tmp_path / "a.mcap", "rb") as f:  # messages in file order are in time order
        times = [m.log_time for _, _, m in make_reader(f).iter_messages(log_time_order=False)]
    assert times == sorted(times)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"world": "moon"}, "--world.*urban"),
        ({"sensor": "hdl32"}, "--sensor"),
        ({"imu_grade": "tactical"}, "--imu"),
        ({"seconds": 0}, "--seconds"),
        ({"seconds": -2.0}, "--seconds"),
        ({"seconds": 0.05}, "--seconds"),
        ({"seconds": 1.0, "trajectory": KITTI_POSES}, "either"),
        ({"max_scans": 0}, "--max-scans"),
    ],
)
def test_bad_options_are_rejected(tmp_path, kwargs, match):
    with pytest.raises(SimulationError, match=match):
        simulate_log(tmp_path / "x.mcap", **kwargs)
    assert not (tmp_path / "x.mcap").exists()


def test_bad_trajectory_file_is_rejected(tmp_path):
    bad = tmp_path / "bad.txt"
    bad.write_text("1 0 0 0 0 1 0 0 0 0 1\n")
    with pytest.raises(SimulationError, match="--trajectory"):
        simulate_log(tmp_path / "x.mcap", trajectory=bad)


def test_kitti_trajectory_is_the_lidar_path():
    if not KITTI_POSES.is_file():
        pytest.skip(f"shared KITTI data absent: {KITTI_POSES}")
    traj = kitti_trajectory(KITTI_POSES, max_scans=60)
    T_cam = read_kitti_poses(KITTI_POSES)[:60]
    T_lidar = inv_pose(KITTI_TR_00_02) @ T_cam @ KITTI_TR_00_02
    T = traj.poses(np.arange(60) * 0.1)
    assert np.max(np.linalg.norm(T[:, :3, 3] - T_lidar[:, :3, 3], axis=1)) < 0.05
    assert np.all(T[:, 2, 2] > 0.99)  # z up
    assert T[-1, 0, 3] > 20.0  # KITTI 00 starts driving along the LiDAR's x


def test_dataset_is_resumable(tmp_path):
    cfg = {
        "defaults": {"sensor": "vlp16", "seconds": 0.2},
        "sequences": [
            {"name": "00", "split": "train", "world": "country", "seed": 1},
            {"name": "01", "split": "test", "world": "highway", "seed": 2},
        ],
    }
    first = build_dataset(cfg, tmp_path)
    assert first["built"] == ["00", "01"] and (tmp_path / "01.gt_kitti.txt").is_file()
    again = build_dataset(cfg, tmp_path)
    assert again["skipped"] == ["00", "01"] and again["split"]["test"] == ["01"]
    assert (tmp_path / "split.yaml").is_file()


def test_encoded_drive_matches_the_log_encoded_by_the_trainer(tmp_path):
    """simulate_encoded skips the log but gives the trainer's matrices of that same log."""
    from cnnslam.lidar.encoding import Encoder
    from cnnslam.simulation.log import simulate_encoded
    from cnnslam.training.datasets import encode_log, load_encoded

    enc = Encoder(16)
    args = {"world": "urban", "sensor": "vlp16", "seconds": 2.5, "seed": 4}
    simulate_log(tmp_path / "a.mcap", **args)
    meta = simulate_encoded(tmp_path / "a", enc, **args)
    ref = encode_log(tmp_path / "a.mcap", enc, tmp_path / "cache")
    got = load_encoded(tmp_path / "a.images.npy", enc)
    assert meta["scans"] == len(got) == len(ref) == 25 and meta["encoder"]["n_rings"] == 16
    np.testing.assert_allclose(got.images, ref.images, atol=1e-6)
    np.testing.assert_allclose(got.motion, ref.motion, atol=1e-6)
    assert got.motion[-1][0, 3] > 0.01  # moving off after the standing start
    with pytest.raises(Exception, match="encoded with"):
        load_encoded(tmp_path / "a.images.npy", Encoder(16, resolution_deg=0.5))


def test_half_sets_keep_the_matrices_rounded_and_are_read_as_float32_samples(tmp_path):
    """--half stores float16 (rounding only); the trainer's samples read them as float32."""
    from cnnslam.lidar.encoding import Encoder
    from cnnslam.simulation.dataset import build_dataset
    from cnnslam.training.datasets import PairDataset, load_encoded

    enc = Encoder(16, 1.0)
    cfg = {"sequences": [{"name": "a", "world": "urban", "sensor": "vlp16", "seconds": 2.5,
                          "seed": 4}]}  # fmt: skip
    build_dataset(cfg, tmp_path / "full", encoder=enc)
    build_dataset(cfg, tmp_path / "half", encoder=enc, half=True)
    full = load_encoded(tmp_path / "full" / "a.images.npy", enc)
    half = load_encoded(tmp_path / "half" / "a.images.npy", enc)
    assert (full.images.dtype, half.images.dtype) == (np.float32, np.float16)
    np.testing.assert_allclose(half.images, full.images, rtol=1e-3, atol=1e-3)
    assert not np.array_equal(half.images, full.images)  # rounded, not the same bytes
    np.testing.assert_array_equal(half.motion, full.motion)
    pairs = PairDataset([half], 2, "t", np.ones(3), augment_yaw_deg=5.0, mirror_prob=1.0)
    x, y = pairs[len(pairs) - 1][:2]
    assert x.numpy().dtype == np.float32 and tuple(x.shape) == (3, 3, 16, 360)
    assert tuple(y.shape) == (3,) and float(y[0]) > 0.05  # moving forward
    with pytest.raises(Exception, match="encoded with"):
        load_encoded(tmp_path / "full" / "a.images.npy", Encoder(16, 0.5))


def test_encoded_sets_round_trip_without_torch(tmp_path):
    """The encoded-set format (cnnslam.lidar.encoded_set) and the dataset builder import no
    torch; a drive written is read back whole, and one without its .json is not complete."""
    import subprocess
    import sys

    code = (
        "import sys, cnnslam.simulation, cnnslam.simulation.dataset, cnnslam.lidar.encoded_set;"
        "assert 'torch' not in sys.modules, 'torch imported'"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    from cnnslam.lidar.encoded_set import is_complete, read_encoded, save_encoded

    images = np.arange(2 * 3 * 4 * 6, dtype=np.float16).reshape(2, 3, 4, 6)
    motion = np.stack([np.eye(4), np.eye(4)])
    motion[1, 0, 3] = 0.5
    settings = {"n_rings": 4, "resolution_deg": 60.0, "height_norm_m": 3.0, "min_depth_m": 1.0}
    save_encoded(tmp_path / "d", images, motion, {"encoder": settings, "seed": 3})
    got, got_motion, got_settings = read_encoded(tmp_path / "d.images.npy")
    np.testing.assert_array_equal(got, images)
    np.testing.assert_array_equal(got_motion, motion)
    assert got_settings == settings and is_complete(tmp_path / "d")
    (tmp_path / "d.json").unlink()
    assert not is_complete(tmp_path / "d")
    with pytest.raises(ValueError, match="encoder settings"):
        save_encoded(tmp_path / "e", images, motion, {"seed": 3})


def test_chunks_cut_a_trajectory_into_short_drives_in_new_worlds(tmp_path):
    from cnnslam.simulation.dataset import load_config

    poses = tmp_path / "p.txt"
    lines = [f"1 0 0 0 0 1 0 0 0 0 1 {0.5 * k}" for k in range(30)]  # 0.5 m a frame along z_cam
    poses.write_text("\n".join(lines) + "\n")
    cfg = {
        "root": str(tmp_path),
        "defaults": {"sensor": "vlp16", "split": "train"},
        "chunks": [
            {"prefix": "k", "trajectory": "p.txt", "chunk_scans": 8, "every_scans": 10,
             "worlds": ["urban", "country"], "seed": 50},
            {"prefix": "car", "seconds": 1.5, "count": 2, "worlds": "highway", "seed": 70},
        ],
    }  # fmt: skip
    seqs = load_config(cfg)["sequences"]
    assert [s["name"] for s in seqs] == ["k-000", "k-001", "k-002", "car-000", "car-001"]
    assert [s.get("start_scan") for s in seqs[:3]] == [0, 10, 20]
    assert [s["world"] for s in seqs] == ["urban", "country", "urban", "highway", "highway"]
    assert [s["seed"] for s in seqs] == [50, 51, 52, 70, 71]
    assert seqs[0]["max_scans"] == 8 and seqs[0]["sensor"] == "vlp16"
    from cnnslam.lidar.encoding import Encoder

    out = build_dataset(cfg, tmp_path / "enc", encoder=Encoder(16), shard=(1, 2))
    assert out["built"] == ["k-001", "car-000"]  # every 2nd sequence from the 2nd
    mot = np.load(tmp_path / "enc" / "k-001.motion.npy")
    assert mot.shape == (8, 4, 4) and np.allclose(mot[1:, 0, 3], 0.5, atol=0.02)
    shifted = {**cfg, "chunks": [{**cfg["chunks"][0], "first_scan": 5}]}
    assert [s.get("start_scan") for s in load_config(shifted)["sequences"]] == [5, 15]
    with pytest.raises(SimulationError, match="first_scan 30 is not a scan"):
        load_config({**cfg, "chunks": [{**cfg["chunks"][0], "first_scan": 30}]})
    with pytest.raises(SimulationError, match="unknown keys"):
        load_config({"chunks": [{"prefix": "x", "lenght": 3}]})
    with pytest.raises(SimulationError, match="start_scan 40"):
        kitti_trajectory(poses, start_scan=40)


def test_sets_repeat_the_chunk_blocks_with_their_own_names_first_scans_and_seeds(tmp_path):
    """One config, several sets: each set's drives named by its prefix before the block's,
    its pieces from its first_scan, its seeds its own plus the block's."""
    from cnnslam.simulation.dataset import load_config

    poses = tmp_path / "p.txt"
    poses.write_text("".join(f"1 0 0 0 0 1 0 0 0 0 1 {0.5 * k}\n" for k in range(30)))
    block = {"prefix": "00", "trajectory": "p.txt", "chunk_scans": 8, "every_scans": 10,
             "seed": 1000, "worlds": ["urban", "country"]}  # fmt: skip
    cfg = {
        "root": str(tmp_path),
        "sets": [{"prefix": "g", "first_scan": 5, "seed": 160000}, {"prefix": "h", "seed": 0}],
        "chunks": [block],
    }
    seqs = load_config(cfg)["sequences"]
    assert [s["name"] for s in seqs] == [
        f"{p}00-{i:03d}" for p in "gh" for i in range(2 + (p == "h"))
    ]
    assert [s["start_scan"] for s in seqs] == [5, 15, 0, 10, 20]
    assert [s["seed"] for s in seqs] == [161000, 161001, 1000, 1001, 1002]
    assert block["prefix"] == "00"  # the config's own blocks stay as written
    for bad in ([], [{"first_scan": 3}], [{"prefix": "g", "worlds": ["urban"]}]):
        with pytest.raises(SimulationError, match="set"):
            load_config({**cfg, "sets": bad})


def test_standing_still_drive_still_has_a_road():
    T = np.tile(np.eye(4), (20, 1, 1))
    T[:, 2, 3] = 1.73
    stations = Trajectory(T, 0.1).path(1.0, 1.73)
    assert stations.shape == (2, 3) and np.allclose(stations[1] - stations[0], [1, 0, 0])
    World("urban", stations, seed=1)  # builds: the road runs along the heading


def test_tilted_mount_gives_the_motion_a_vertical_part():
    T = np.tile(np.eye(4), (30, 1, 1))
    T[:, 0, 3] = np.arange(30) * 1.0  # 1 m a step along x
    pitch = np.deg2rad(3.0)
    M = np.eye(4)
    M[:3, :3] = [[np.cos(pitch), 0, np.sin(pitch)], [0, 1, 0], [-np.sin(pitch), 0, np.cos(pitch)]]
    tilted = Trajectory(T, 0.1).mounted(M).poses(np.array([1.0, 1.1]))
    step = inv_pose(tilted[0]) @ tilted[1]
    np.testing.assert_allclose(step[:3, 3], [np.cos(pitch), 0, np.sin(pitch)], atol=1e-9)


def test_climbing_adds_a_steady_vertical_rate_and_the_drive_records_it(tmp_path):
    from cnnslam.lidar.encoding import Encoder
    from cnnslam.simulation.log import simulate_encoded

    T = np.tile(np.eye(4), (30, 1, 1))
    T[:, 0, 3] = np.arange(30) * 1.0
    P = Trajectory(T, 0.1).climbing(1.5).poses(np.array([1.0, 1.1, 2.0]))
    step = inv_pose(P[0]) @ P[1]
    np.testing.assert_allclose(step[:3, 3], [1.0, 0.0, 0.15], atol=1e-9)
    np.testing.assert_allclose(P[2, :3, :3], np.eye(3), atol=1e-12)  # orientation unchanged
    # A drive with climb_mps: one seeded rate in 0..climb_mps for the whole drive.
    args = {"world": "urban", "sensor": "vlp16", "seconds": 1.5, "seed": 3}
    meta = simulate_encoded(tmp_path / "c", Encoder(16), climb_mps=2.0, **args)
    flat = np.load(tmp_path / "c.motion.npy")
    rate = np.random.default_rng([3, 4]).uniform(0, 1) * 2.0
    assert meta["climb_mps"] == 2.0 and rate > 0.2
    np.testing.assert_allclose(flat[1:, 2, 3], rate * 0.1, atol=0.01)
    with pytest.raises(SimulationError, match="climb_mps"):
        simulate_encoded(tmp_path / "d", Encoder(16), climb_mps=-1.0, **args)


def test_hills_pitch_the_car_along_its_road_and_the_drive_records_them(tmp_path):
    from cnnslam.lidar.encoding import Encoder
    from cnnslam.simulation.log import simulate_encoded

    T = np.tile(np.eye(4), (60, 1, 1))
    T[:, 0, 3] = np.arange(60) * 1.0  # 1 m a scan along x
    P = Trajectory(T, 0.1).hilly(0.1, np.random.default_rng(4)).poses(np.arange(1, 55) * 0.1)
    nose = P[:, :3, 0]
    slope_nose = nose[:, 2] / nose[:, 0]
    slope_path = np.gradient(P[:, 2, 3], P[:, 0, 3])
    # The car points where its road goes: nose-up on a climb, down on a descent.
    np.testing.assert_allclose(slope_path, slope_nose, atol=2e-3)
    assert 0.02 < np.abs(slope_path).max() <= 0.1 + 2e-3
    np.testing.assert_allclose(P[:, 1, 3], 0.0, atol=1e-9)  # still on its line
    np.testing.assert_allclose(P[:, 2, 1], 0.0, atol=1e-9)  # pitched, not rolled
    # Standing still on its slope it neither rises nor sinks nor turns.
    still = Trajectory(np.tile(np.eye(4), (10, 1, 1)), 0.1).hilly(0.1, np.random.default_rng(4))
    S = still.poses(np.array([0.2, 0.7]))
    np.testing.assert_allclose(S[1], S[0], atol=1e-12)
    np.testing.assert_allclose(S[:, :3, 3], 0.0, atol=1e-12)
    args = {"world": "country", "sensor": "vlp16", "seconds": 1.5, "seed": 3}
    meta = simulate_encoded(tmp_path / "h", Encoder(16), hill_grade=0.12, **args)
    assert meta["hill_grade"] == 0.12
    for bad in (-0.05, 0.5):
        with pytest.raises(SimulationError, match="hill_grade"):
            simulate_encoded(tmp_path / "e", Encoder(16), hill_grade=bad, **args)


def _steps(traj: Trajectory, seconds: float) -> tuple[np.ndarray, np.ndarray]:
    P = traj.poses(np.arange(0.0, seconds, 0.1))
    M = np.linalg.inv(P[:-1]) @ P[1:]
    return np.linalg.norm(M[:, :3, 3], axis=1), np.degrees(
        [rotation_angle(R) for R in M[:, :3, :3]]
    )


def test_turns_style_drives_slow_sharp_junction_turns():
    speed, turn = [], []
    for seed in range(12):
        s, a = _steps(car_trajectory(7.0, seed, style="turns"), 6.0)
        speed.append(s), turn.append(a)
    speed, turn = np.concatenate(speed), np.concatenate(turn)
    # 1.5-6 m/s on 5-15 m radii: 0.15-0.6 m and up to ~4 deg a 10 Hz sweep, moving from the start.
    assert speed.max() < 0.75 and np.median(speed) > 0.15
    assert np.mean((turn > 2.5) & (speed < 0.5)) > 0.02
    cruise = np.concatenate([_steps(car_trajectory(7.0, s), 6.0)[1] for s in range(12)])
    assert np.mean(cruise > 2.5) < 0.005  # the cruising drive keeps radii >= 20 m
    with pytest.raises(SimulationError, match="drive style"):
        car_trajectory(5.0, 0, style="slalom")
    with pytest.raises(SimulationError, match="drive_style"):
        simulate_log("/nonexistent/x.mcap", trajectory=KITTI_POSES, drive_style="turns")


def test_fast_style_drives_main_road_speeds_from_the_first_sweep():
    fast = [_steps(car_trajectory(7.0, s, style="fast"), 6.0)[0] for s in range(12)]
    speed = np.concatenate(fast)
    # 13-24 m/s targets, moving from the start and never stopping: 1.3-2.4 m a 10 Hz sweep.
    assert speed.min() > 1.1 and speed.max() < 2.45
    assert np.mean(speed > 1.8) > 0.3
    cruise = np.concatenate([_steps(car_trajectory(7.0, s), 6.0)[0] for s in range(12)])
    assert cruise.min() < 0.05  # the cruising drive starts at rest


def test_convoy_cars_keep_pace_with_the_sensor_and_leave_the_other_traffic_alone(tmp_path):
    from cnnslam.lidar.encoding import Encoder
    from cnnslam.simulation.log import simulate_encoded
    from cnnslam.simulation.world import Traffic

    stations = np.c_[np.arange(400.0), np.zeros(400), np.zeros(400)]  # a straight road
    world = World("highway", stations, seed=5)
    plain, busy = Traffic(world, 5), Traffic(world, 5, convoy=3)
    # The other cars are drawn as before: drives made without convoy cars stay the same.
    for a in ("s0", "speed", "lateral", "direction"):
        np.testing.assert_array_equal(getattr(plain, a), getattr(busy, a))
    # The sensor at 20 m/s for 10 s: each convoy car's centre stays within its swing of its gap
    # and moves at most 3 m/s relative to the sensor.
    rel = []
    for t in np.arange(0.0, 10.0, 0.1):
        center = np.array([20.0 * t + 0.3, 0.0, 1.7])  # at station 150 + x (the run-out)
        assert abs(busy._ego_s(center) - (150.3 + 20.0 * t)) < 1e-6
        rel.append(busy.convoy_gaps(t))
    rel = np.array(rel)
    assert np.all(np.abs(rel - busy.c_gap) <= busy.c_amp + 1e-9)
    assert np.abs(np.diff(rel, axis=0)).max() / 0.1 <= 3.0 + 1e-6
    own = busy.c_lateral == 0.0
    assert np.all(np.abs(rel[:, own]) >= 7.0 - 1e-9)  # never into the sensor's own car
    # In a drive: the scans change, the motion does not.
    args = {"world": "urban", "sensor": "vlp16", "seconds": 1.0, "seed": 2}
    for bad in (-1, 1.5, "two"):
        with pytest.raises(SimulationError, match="convoy must be a whole number"):
            simulate_encoded(tmp_path / "a", Encoder(16), convoy=bad, **args)
    with pytest.raises(SimulationError, match="moving_objects"):
        simulate_encoded(tmp_path / "b", Encoder(16), convoy=1, moving_objects=False, **args)
    meta = simulate_encoded(tmp_path / "c", Encoder(16), convoy=2, **args)
    simulate_encoded(tmp_path / "d", Encoder(16), **args)
    assert meta["convoy"] == 2
    np.testing.assert_array_equal(
        np.load(tmp_path / "c.motion.npy"), np.load(tmp_path / "d.motion.npy")
    )
    img_c, img_d = np.load(tmp_path / "c.images.npy"), np.load(tmp_path / "d.images.npy")
    assert np.mean(np.any(img_c != img_d, axis=1)) > 0.01  # over 1 % of the cells see a car
    # A chunk block passes its convoy on to each of its drives.
    from cnnslam.simulation.dataset import load_config

    blocks = {"defaults": {"convoy": 2}, "chunks": [{"prefix": "k", "count": 2, "convoy": 3}, {}]}
    assert [s["convoy"] for s in load_config(blocks)["sequences"]] == [3, 3] + [2] * 10
