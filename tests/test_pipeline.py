# SPDX-License-Identifier: MIT
"""End to end on short simulated logs: the graph, IMU and map machinery with known translations."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from cnnslam import odometry
from cnnslam.config import load_config
from cnnslam.errors import CheckpointError
from cnnslam.geometry import inv_pose, make_pose, rot_y, so3_exp, so3_log
from cnnslam.imu import imu_rotations
from cnnslam.io.mcap import McapReader, McapWriter
from cnnslam.io.ply import read_ply
from cnnslam.io.trajectory import read_kitti_poses, read_tum, write_kitti_poses
from cnnslam.lidar.encoding import Encoder
from cnnslam.nn.shipped import REFINER
from cnnslam.pipeline import Mapper
from cnnslam.simulation import simulate_log

N_SCANS = 30


@pytest.fixture(scope="module")
def drive(tmp_path_factory):
    """A 30-scan VLP-16 log along a gentle left curve at 8 m/s, with its ground truth."""
    d = tmp_path_factory.mktemp("drive")
    # KITTI camera frame (x right, y down, z forward): forward is +z, a left turn is -yaw about y.
    cam = [make_pose(rot_y(-0.01 * k), [0.0, 0.0, 0.8 * k]) for k in range(N_SCANS + 5)]
    for k in range(1, len(cam)):
        step = make_pose(rot_y(-0.01), [0.0, 0.0, 0.8])
        cam[k] = cam[k - 1] @ step
    write_kitti_poses(d / "cam.txt", np.stack(cam))
    log = d / "drive.mcap"
    simulate_log(
        log,
        world="urban",
        sensor="vlp16",
        imu_grade="oxts-rt3003",
        trajectory=d / "cam.txt",
        max_scans=N_SCANS,
        seed=5,
        moving_objects=False,
    )
    gt = read_kitti_poses(d / "drive.gt_kitti.txt")
    return log, gt


class OracleTranslations:
    """A stand-in for CNN-t that returns the ground-truth translations (tests the rest)."""

    def __init__(self, gt: np.ndarray, bias_m: float = 0.0):
        self.steps = [(inv_pose(a) @ b)[:3, 3] for a, b in zip(gt[:-1], gt[1:], strict=True)]
        self.n = 0
        self.bias_m = bias_m
        self.n_previous = 1

    def encoder(self):
        return Encoder(n_rings=16)

    def push(self, image):
        self.n += 1
        if self.n == 1:
            return None
        t = self.steps[self.n - 2] + self.bias_m
        return t, np.eye(3) * 0.02**2


class OracleRotations:
    """A stand-in for CNN-R returning the ground-truth rotations."""

    def __init__(self, gt: np.ndarray):
        self.steps = [(inv_pose(a) @ b)[:3, :3] for a, b in zip(gt[:-1], gt[1:], strict=True)]
        self.n = 0
        self.n_previous = 1

    def predict(self, frames):
        self.n += 1
        return self.steps[self.n - 1], np.eye(3) * 1e-3**2


class ConstantRefiner:
    """A stand-in for the refining CNN-t: reads the same motion left from any frames."""

    n_previous = 2
    warp_by_elevation = False

    def __init__(self, u):
        self.u, self.shapes = np.asarray(u, dtype=np.float64), []

    def encoder(self):
        return Encoder(n_rings=16)

    def predict(self, frames):
        self.shapes.append(frames.shape)
        return self.u, np.eye(3)


def _run(monkeypatch, log, gt, out, overrides=None, refiner=None, **oracle):
    monkeypatch.setattr(
        odometry, "translation_model", lambda cfg, rings=None: OracleTranslations(gt, **oracle)
    )
    monkeypatch.setattr(odometry, "rotation_model", lambda path, threads=1: OracleRotations(gt))
    monkeypatch.setattr(odometry, "translation_refiner", lambda cfg, first, *_: refiner)
    # The paper's CNN + IMU path: these tests hold the graph and IMU machinery to known answers
    # (registration has its own tests).
    overrides = {"odometry": {"registration": False}, **(overrides or {})}
    return Mapper(load_config(None, overrides), log, out).run()


def _lidar_only(log, folder):
    """A copy of the log with its scans alone (no IMU, no ground truth)."""
    out = folder / "lidar_only.mcap"
    with McapWriter(out) as w:
        for scan in McapReader(log):
            w.write_scan(scan)
    return out


def _ate(gt, est):
    return float(np.sqrt(np.mean(np.sum((gt[:, :3, 3] - est[:, :3, 3]) ** 2, axis=1))))


def test_true_translations_and_imu_rotations_give_the_true_trajectory(drive, tmp_path, monkeypatch):
    log, gt = drive
    summary = _run(monkeypatch, log, gt, tmp_path)
    est = read_kitti_poses(tmp_path / "poses_kitti.txt")
    assert est.shape == (N_SCANS, 4, 4)
    assert summary.rotation_source == {"imu": N_SCANS - 1}
    # IMU rotations of a navigation-grade unit over 3 s: centimetres, not metres.
    assert _ate(gt, est) < 0.05
    yaw_err = np.degrees(np.linalg.norm(so3_log(gt[-1, :3, :3].T @ est[-1, :3, :3])))
    assert yaw_err < 0.1


def test_the_refiner_adds_the_motion_it_reads_from_the_third_scan_on(drive, tmp_path, monkeypatch):
    log, gt = drive
    u = np.array([0.05, -0.02, 0.0])
    refiner = ConstantRefiner(u)
    # Rotation mode: the IMU's velocities would pull the steps back from the refiner's offset.
    overrides = {"imu": {"use_gravity": False}, "graph": {"imu_mode": "rotation"}}
    _run(monkeypatch, log, gt, tmp_path, overrides, refiner=refiner)
    est = read_kitti_poses(tmp_path / "poses_kitti.txt")
    assert refiner.shapes == [(3, 3, 16, 360)] * (N_SCANS - 2)
    steps = np.stack([inv_pose(a) @ b for a, b in zip(est[:-1], est[1:], strict=True)])
    true = np.stack([inv_pose(a) @ b for a, b in zip(gt[:-1], gt[1:], strict=True)])
    moved = np.einsum("kij,j->ki", true[:, :3, :3], u)  # R u of each step
    np.testing.assert_allclose(steps[0, :3, 3], true[0, :3, 3], atol=5e-3)  # one step: kept
    np.testing.assert_allclose(steps[1:, :3, 3], true[1:, :3, 3] + moved[1:], atol=5e-3)


def test_refiner_checkpoints_are_checked_against_the_translation_model(tmp_path):
    cfg = load_config(None, {"model": {"refine_checkpoint": str(tmp_path / "none.pt")}})
    first = odometry.translation_model(cfg.model)
    with pytest.raises(CheckpointError, match="none.pt: no refining translation model"):
        odometry.translation_refiner(cfg.model, first)
    assert (
        odometry.translation_refiner(load_config(None, {"model": {"refine": False}}).model, first)
        is None
    )
    shipped = odometry.translation_refiner(load_config(None, {}).model, first)
    assert shipped.settings == first.settings and shipped.n_previous == first.n_previous
    first.settings = type(first.settings)(n_rings=16)
    # a 16-beam first pass: the shipped (64-beam) refiner is left out, a named one is checked
    assert odometry.translation_refiner(load_config(None, {}).model, first) is None
    named = load_config(None, {"model": {"refine_checkpoint": str(REFINER)}})
    with pytest.raises(CheckpointError, match="the refining model encodes"):
        odometry.translation_refiner(named.model, first)


def test_results_folder_is_complete_and_consistent(drive, tmp_path, monkeypatch):
    log, gt = drive
    _run(monkeypatch, log, gt, tmp_path)
    est = read_kitti_poses(tmp_path / "poses_kitti.txt")
    stamps, tum = read_tum(tmp_path / "poses_tum.txt")
    assert np.allclose(tum, est, atol=1e-6)
    scan_stamps = [s.stamp_ns for s in McapReader(log)]
    assert np.allclose(stamps, np.asarray(scan_stamps) * 1e-9, atol=1e-6)
    ply = read_ply(tmp_path / "map.ply")
    assert {"x", "y", "z", "intensity", "red", "green", "blue"} <= set(ply)
    assert len(ply["x"]) > 10_000
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["scans"] == N_SCANS and summary["map_points"] == len(ply["x"])
    assert summary["evaluation"]["ate_rmse_m"] < 0.05
    assert load_config(tmp_path / "config.yaml").mapping.voxel_size_m == 0.2
    assert (tmp_path / "map_topview.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_map_points_lie_on_the_world_where_the_poses_are_right(drive, tmp_path, monkeypatch):
    """A biased translation smears the map: the same wall seen twice lands in two places."""
    log, gt = drive
    _run(monkeypatch, log, gt, tmp_path / "good")
    _run(monkeypatch, log, gt, tmp_path / "bad", bias_m=0.3)
    good = len(read_ply(tmp_path / "good" / "map.ply")["x"])
    bad = len(read_ply(tmp_path / "bad" / "map.ply")["x"])
    assert bad > 1.2 * good  # more occupied voxels: the registration is worse


def test_incremental_mode_matches_batch(drive, tmp_path, monkeypatch):
    log, gt = drive
    _run(monkeypatch, log, gt, tmp_path / "b")
    _run(monkeypatch, log, gt, tmp_path / "i", {"graph": {"mode": "incremental"}})
    b = read_kitti_poses(tmp_path / "b" / "poses_kitti.txt")
    i = read_kitti_poses(tmp_path / "i" / "poses_kitti.txt")
    assert np.abs(b[:, :3, 3] - i[:, :3, 3]).max() < 1e-3


def test_full_imu_preintegration_mode(drive, tmp_path, monkeypatch):
    log, gt = drive
    _run(monkeypatch, log, gt, tmp_path, {"graph": {"imu_mode": "preintegration"}})
    est = read_kitti_poses(tmp_path / "poses_kitti.txt")
    assert _ate(gt, est) < 0.1


def test_without_imu_rotation_comes_from_the_network(drive, tmp_path, monkeypatch):
    log, gt = drive
    lidar_only = _lidar_only(log, tmp_path)
    summary = _run(monkeypatch, lidar_only, gt, tmp_path / "out")
    assert summary.rotation_source == {"network": N_SCANS - 1}
    assert any("no IMU" in w["message"] for w in summary.warnings)
    est = read_kitti_poses(tmp_path / "out" / "poses_kitti.txt")
    assert _ate(gt, est) < 0.05


def test_interrupt_keeps_what_was_finished(drive, tmp_path, monkeypatch):
    log, gt = drive

    def interrupt(done: int, total) -> None:  # Ctrl-C after the 12th scan
        if done == 12:
            raise KeyboardInterrupt

    monkeypatch.setattr(
        odometry, "translation_model", lambda cfg, rings=None: OracleTranslations(gt)
    )
    monkeypatch.setattr(odometry, "translation_refiner", lambda cfg, first, *_: None)
    summary = Mapper(load_config(), log, tmp_path, progress=interrupt).run()
    assert summary.interrupted and summary.scans == 12
    assert read_kitti_poses(tmp_path / "poses_kitti.txt").shape == (12, 4, 4)
    assert len(read_ply(tmp_path / "map.ply")["x"]) > 1000
    assert not list(tmp_path.glob(".*tmp*"))  # no temporary files left behind


def test_sparse_scans_are_skipped_and_counted_once(drive, tmp_path, monkeypatch):
    log, gt = drive
    sparse = tmp_path / "sparse.mcap"
    reader = McapReader(log)
    with McapWriter(sparse) as w:
        w.write_imu(*(getattr(reader.imu(), a) for a in ("stamp_ns", "gyro", "accel")))
        for k, scan in enumerate(reader):
            w.write_scan(scan.select(np.arange(len(scan)) < 500) if k in (10, 20) else scan)
    keep = np.array([k not in (10, 20) for k in range(N_SCANS)])
    summary = _run(monkeypatch, sparse, gt[keep], tmp_path / "out")
    assert summary.scans == N_SCANS - 2
    [w] = [w for w in summary.warnings if "fewer than" in w["message"]]
    assert w["count"] == 2  # both passes read them, only the first counts


def test_gyro_bias_is_removed_from_a_static_start(tmp_path):
    """Rotations from a MEMS IMU with bias: the static-start estimate keeps yaw from drifting."""
    from cnnslam.config import ImuConfig
    from cnnslam.types import ImuSamples

    t = np.arange(0, 5.0, 0.01)
    bias = np.array([0.002, -0.001, 0.003])  # rad/s
    rate = np.where(t[:, None] > 1.0, [0.0, 0.0, 0.1], 0.0)  # still for 1 s, then turn
    imu = ImuSamples(
        (t * 1e9).astype(np.int64), rate + bias, np.tile([0.0, 0.0, 9.80665], (len(t), 1))
    )
    rot = imu_rotations(ImuConfig(), imu)
    R, _ = rot.between(int(2e9), int(4e9))
    assert np.allclose(so3_log(R), [0, 0, 0.2], atol=1e-4)
    assert np.allclose(R, so3_exp([0, 0, 0.2]), atol=1e-4)


def _cli(*args):
    return subprocess.run(
        [sys.executable, "-m", "cnnslam.cli", *args], capture_output=True, text=True, timeout=120
    )


def test_cli_bad_input_is_one_line(tmp_path):
    r = _cli("map", str(tmp_path / "nope.mcap"), "-o", str(tmp_path / "out"))
    assert r.returncode == 1
    assert "Traceback" not in r.stderr
    assert r.stderr.strip().splitlines()[-1].startswith("cnnslam: error:")
    assert "nope.mcap" in r.stderr
    (tmp_path / "text.mcap").write_text("not a log")
    r = _cli("info", str(tmp_path / "text.mcap"))
    assert r.returncode == 1 and "not an MCAP file" in r.stderr and "Traceback" not in r.stderr
    r = _cli("simulate", "-o", str(tmp_path / "x.mcap"), "--sensor", "hdl99")
    assert r.returncode == 1 and "hdl64e" in r.stderr and "Traceback" not in r.stderr
    r = _cli("dataset", "configs/dataset/quick.yaml", "-o", str(tmp_path / "d"), "--half")
    assert r.returncode == 1 and "--encoded" in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "d").exists()


def test_cli_help_and_dump_config():
    r = _cli("--help")
    assert r.returncode == 0
    for verb in ("info", "simulate", "dataset", "convert", "train", "map", "eval", "demo"):
        assert verb in r.stdout
    r = _cli("dump-config")
    assert r.returncode == 0 and "voxel_size_m" in r.stdout


def test_worker_applies_in_order_and_hands_its_error_back():
    from cnnslam.pipeline import _Worker

    seen = []
    w = _Worker(seen.append, "t")
    for k in range(10):
        w.put(k)
    w.close()
    assert seen == list(range(10))

    def fail(k):
        if k == 2:
            raise ValueError("bad sweep 2")
        seen.append(k)

    seen.clear()
    w = _Worker(fail, "t")
    for k in range(5):
        try:
            w.put(k)
        except ValueError:
            break
    with pytest.raises(ValueError, match="bad sweep 2"):
        w.close()
    assert seen == [0, 1]  # nothing after the failure is applied


def test_without_imu_classifiers_give_their_axes_and_cnn_r_the_rest(drive, tmp_path, monkeypatch):
    """model.rotation_classifiers (Sec. III-C): a yaw classifier's W = 3 angle becomes each
    step's yaw, CNN-R (here an oracle) gives roll and pitch."""
    import torch

    from cnnslam.geometry import matrix_to_rpy
    from cnnslam.nn.checkpoint import build_network, save_checkpoint
    from cnnslam.nn.models import ClassifierRotationModel

    log, gt = drive
    lidar_only = _lidar_only(log, tmp_path)
    torch.manual_seed(0)
    net = build_network(
        {
            "kind": "classifier",
            "axis": "z",
            "max_deg": 0.5,
            "n_classes": 5,
            "n_rings": 16,
            "cols": 1800,
            "channels": [4, 8],
        }
    )
    ckpt = tmp_path / "yaw.pt"
    save_checkpoint(ckpt, net, Encoder(16, 0.2).settings.to_dict())
    overrides = {"model": {"rotation_classifiers": [str(ckpt)]}}
    summary = _run(monkeypatch, lidar_only, gt, tmp_path / "out", overrides)
    assert summary.rotation_source == {"classifier": N_SCANS - 1}
    est = read_kitti_poses(tmp_path / "out" / "poses_kitti.txt")
    model = ClassifierRotationModel.load([ckpt])
    scans = list(McapReader(lidar_only))
    yaws = []
    for k in (1, 2, 10):
        prev = model.encoder().encode_scan(scans[k - 1])
        probs = model.axis_probabilities(prev, scans[k].xyz, scans[k].intensity, scans[k].ring)
        want = matrix_to_rpy(
            model.estimate_with(probs, (inv_pose(gt[k - 1]) @ gt[k])[:3, :3], np.eye(3))[0]
        )
        got = matrix_to_rpy((inv_pose(est[k - 1]) @ est[k])[:3, :3])
        true = matrix_to_rpy((inv_pose(gt[k - 1]) @ gt[k])[:3, :3])
        np.testing.assert_allclose(got, want, atol=1e-6)
        np.testing.assert_allclose(got[:2], true[:2], atol=1e-6)  # roll and pitch from CNN-R
        yaws.append(got[2])
    assert abs(want[2]) <= np.radians(0.5) and len(set(np.round(yaws, 9))) > 1
    overrides["model"]["rotation_classifiers"] = [str(tmp_path / "none.pt")]
    with pytest.raises(CheckpointError, match="none.pt"):
        _run(monkeypatch, lidar_only, gt, tmp_path / "out2", overrides)
