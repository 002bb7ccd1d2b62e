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


def test_shipped_checkpoint_loads_without_pickled_objects():
    blob = torch.load(SHIPPED, map_location="cpu", weights_only=True)
    assert "optimizer" not in blob  # stripped for shipping
    ckpt = load_checkpoint(SHIPPED)
    assert ckpt.encoder == {
        "n_rings": 64,
        "resolution_deg": 1.0,
        "height_norm_m": 3.0,
        "min_depth_m": 1.0,
    }
    assert ckpt.net_config["kind"] == "Rt" and ckpt.meta["recipe"] == "configs/train/default.yaml"


def test_shipped_model_predicts_forward_motion_of_a_plausible_size():
    t_model = TranslationModel.load(SHIPPED, threads=1)
    r_model = RotationModel.load(SHIPPED, threads=1)
    rng = np.random.default_rng(0)
    frames = (
        rng.normal(0, 0.1, (2, 3, 64, 360)).astype(np.float32)
        + np.array([-0.4, 2.4, 0.3], np.float32)[None, :, None, None]
    )
    t, cov = t_model.predict(frames)
    R, R_cov = r_model.predict(frames)
    assert t.shape == (3,) and cov.shape == (3, 3) and np.all(np.linalg.eigvalsh(cov) > 0)
    assert np.allclose(R @ R.T, np.eye(3), atol=1e-6) and np.all(np.diag(R_cov) > 0)
    assert abs(t[0]) < 5.0  # metres in 0.1 s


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
