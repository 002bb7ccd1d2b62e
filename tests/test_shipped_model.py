# SPDX-License-Identifier: MIT
"""The model shipped in cnnslam/weights: safe to load, fits the HDL-64E encoding, runs the demo."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from cnnslam import factories
from cnnslam.nn.checkpoint import load_checkpoint
from cnnslam.nn.models import RotationModel, TranslationModel

SHIPPED = factories.SHIPPED_TRANSLATION
pytestmark = pytest.mark.skipif(not SHIPPED.is_file(), reason=f"{SHIPPED} not present")


def _drive(T: np.ndarray, seed: int):
    """The HDL-64E's scan at time t (s) of a drive along poses T, 0.1 s apart, through an urban
    world of the given seed: scans(t, rng)."""
    from cnnslam.lidar.sensors import get_sensor
    from cnnslam.simulation.lidar import LidarSimulator
    from cnnslam.simulation.motion import Trajectory
    from cnnslam.simulation.world import World

    traj = Trajectory(T, 0.1)
    lidar = LidarSimulator(get_sensor("hdl64e"), World("urban", traj.path(1.0, 1.73), seed=seed))
    return lambda t, rng: lidar.scan(traj, t, 0, rng)


def test_shipped_checkpoints_load_without_pickled_objects():
    for path, kinds in (
        (SHIPPED, ("t", "Rt")),
        (factories.SHIPPED_ROTATION, ("R",)),
        (factories.SHIPPED_REFINER, ("t",)),
    ):
        blob = torch.load(path, map_location="cpu", weights_only=True)
        assert "optimizer" not in blob  # stripped for shipping
        ckpt = load_checkpoint(path)
        assert ckpt.encoder == {
            "n_rings": 64,
            "resolution_deg": 1.0,
            "height_norm_m": 3.0,
            "min_depth_m": 1.0,
        }
        assert ckpt.net_config["kind"] in kinds and ckpt.meta["recipe"].startswith("configs/train/")


@pytest.mark.parametrize("step_m", [0.4, 1.6])
def test_shipped_model_reads_the_speed_of_a_simulated_drive(step_m):
    """Known answer: a straight urban drive (a world seed no training drive used) at 4 or
    16 m/s; the shipped CNN-t must find the 0.4 / 1.6 m between sweeps to within 25 %, which
    no constant guess can do for both."""
    T = np.tile(np.eye(4), (40, 1, 1))
    T[:, 0, 3], T[:, 2, 3] = step_m * np.arange(40), 1.73
    scans = _drive(T, seed=424242)
    t_model = TranslationModel.load(SHIPPED, threads=1)
    enc = t_model.encoder()
    rng = np.random.default_rng(0)
    pred = []
    for t0 in (1.0, 2.0, 3.0):
        times = t0 + 0.1 * np.arange(t_model.n_previous + 1)  # N previous frames, then current
        frames = np.stack([enc.encode_scan(scans(t, rng)) for t in times])
        t, cov = t_model.predict(frames)
        assert cov.shape == (3, 3) and np.all(np.linalg.eigvalsh(cov) > 0)
        pred.append(t[0])
    assert abs(np.mean(pred) / step_m - 1.0) < 0.25, pred


@pytest.mark.parametrize("error_m", [-0.15, 0.15])
def test_shipped_refiner_takes_back_most_of_an_error_in_the_first_estimate(error_m):
    """Known answer: a straight urban drive at 10 m/s (a world seed no training drive used),
    the older frames warped by a forward step 0.15 m too short or too long; the refined step
    must be at least twice as close to the true 1.0 m as the estimate it was given."""
    from cnnslam.nn.models import refine_translations

    T = np.tile(np.eye(4), (40, 1, 1))
    T[:, 0, 3], T[:, 2, 3] = np.arange(40), 1.73
    scans = _drive(T, seed=434343)
    refiner = TranslationModel.load(factories.SHIPPED_REFINER, threads=1)
    enc = refiner.encoder()
    rng = np.random.default_rng(1)
    errors = []
    for t0 in (1.0, 2.0, 3.0):
        times = t0 + 0.1 * np.arange(refiner.n_previous + 1)
        frames = np.stack([enc.encode_scan(scans(t, rng)) for t in times])
        steps = np.tile(np.eye(4), (len(times), 1, 1))
        steps[1:, 0, 3] = 1.0 + error_m
        refined = refine_translations(refiner, frames, steps)
        errors.append(refined[-1, 0, 3] - 1.0)
    assert abs(np.mean(errors)) < abs(error_m) / 2, errors


@pytest.mark.parametrize("yaw_deg", [-2.0, 1.0])
def test_shipped_rotation_model_reads_the_turn_of_a_simulated_drive(yaw_deg):
    """Known answer: an urban drive at 1 m a sweep turning right by 2 or left by 1 deg a sweep
    (20 / 10 deg/s; a world seed no training drive used); the shipped CNN-R must find the yaw to
    within 25 %, with a proper rotation and covariance. The first session's CNN-Rt reads
    -1.6 deg for a -3 deg turn."""
    from cnnslam.geometry import make_pose, rot_z, so3_log

    T = [make_pose(t=[0.0, 0.0, 1.73])]
    for _ in range(39):
        T.append(T[-1] @ make_pose(rot_z(np.radians(yaw_deg)), [1.0, 0.0, 0.0]))
    scans = _drive(np.stack(T), seed=434343)
    r_model = RotationModel.load(factories.SHIPPED_ROTATION, threads=1)
    enc = r_model.encoder()
    rng = np.random.default_rng(0)
    yaws = []
    for t0 in (1.0, 2.0, 3.0):
        pair = np.stack([enc.encode_scan(scans(t, rng)) for t in (t0, t0 + 0.1)])
        R, R_cov = r_model.predict(pair)
        assert np.allclose(R @ R.T, np.eye(3), atol=1e-6) and np.all(np.diag(R_cov) > 0)
        yaws.append(np.degrees(so3_log(R)[2]))
    assert abs(np.mean(yaws) / yaw_deg - 1.0) < 0.25, yaws


def test_demo_runs_end_to_end(tmp_path):
    from cnnslam.pipeline import run_demo

    summary = run_demo(tmp_path, seconds=3.0)
    assert summary.scans == 30 and summary.rotation_source == {"imu": 29}
    for name in (
        "map.ply",
        "poses_kitti.txt",
        "poses_tum.txt",
        "summary.json",
        "config.yaml",
        "map_topview.png",
        "demo.mcap",
        "demo.gt_kitti.txt",
    ):
        assert (tmp_path / name).is_file(), name
    data = json.loads((tmp_path / "summary.json").read_text())
    assert data["evaluation"]["gt_distance_m"] >= 0.0 and data["map_points"] > 10_000
