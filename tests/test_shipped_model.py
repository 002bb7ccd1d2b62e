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


def test_shipped_checkpoints_load_without_pickled_objects():
    for path, kinds in ((SHIPPED, ("t", "Rt")), (factories.SHIPPED_ROTATION, ("R", "Rt"))):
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
    from cnnslam.lidar.sensors import get_sensor
    from cnnslam.simulation.lidar import LidarSimulator
    from cnnslam.simulation.motion import Trajectory
    from cnnslam.simulation.world import World

    T = np.tile(np.eye(4), (40, 1, 1))
    T[:, 0, 3], T[:, 2, 3] = step_m * np.arange(40), 1.73
    traj = Trajectory(T, 0.1)
    sensor = get_sensor("hdl64e")
    lidar = LidarSimulator(sensor, World("urban", traj.path(1.0, 1.73), seed=424242))
    t_model = TranslationModel.load(SHIPPED, threads=1)
    enc = t_model.encoder()
    rng = np.random.default_rng(0)
    pred = []
    for t0 in (1.0, 2.0, 3.0):
        pair = np.stack([enc.encode_scan(lidar.scan(traj, t, 0, rng)) for t in (t0, t0 + 0.1)])
        t, cov = t_model.predict(pair)
        assert cov.shape == (3, 3) and np.all(np.linalg.eigvalsh(cov) > 0)
        pred.append(t[0])
    assert abs(np.mean(pred) / step_m - 1.0) < 0.25, pred


def test_shipped_rotation_model_gives_a_rotation_and_covariance():
    r_model = RotationModel.load(factories.SHIPPED_ROTATION, threads=1)
    rng = np.random.default_rng(0)
    frames = (
        rng.normal(0, 0.1, (2, 3, 64, 360)).astype(np.float32)
        + np.array([-0.4, 2.4, 0.3], np.float32)[None, :, None, None]
    )
    R, R_cov = r_model.predict(frames)
    assert np.allclose(R @ R.T, np.eye(3), atol=1e-6) and np.all(np.diag(R_cov) > 0)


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
