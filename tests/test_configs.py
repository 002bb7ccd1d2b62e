# SPDX-License-Identifier: MIT
"""Every shipped config loads: a key renamed in the code would otherwise surface only when a
recipe is rerun, hours into a session."""

from pathlib import Path

import pytest

from cnnslam.errors import SimulationError
from cnnslam.simulation.dataset import load_config
from cnnslam.training import load_train_config

ROOT = Path(__file__).resolve().parents[1]
KITTI_POSES = ROOT.parent / "shared/data/kitti_odometry/poses"


@pytest.mark.parametrize("path", sorted((ROOT / "configs/dataset").glob("*.yaml")), ids=str)
def test_dataset_config_loads(path):
    text = path.read_text()
    if "kitti_odometry/poses" in text and not KITTI_POSES.is_dir():
        pytest.skip(f"{KITTI_POSES} absent")
    seqs = load_config(path)["sequences"]
    assert seqs and all(s.get("split", "train") in ("train", "val", "test") for s in seqs)


@pytest.mark.parametrize("path", sorted((ROOT / "configs/train").glob("*.yaml")), ids=str)
def test_train_config_loads(path):
    cfg = load_train_config(path)
    assert cfg.network.kind and cfg.optim.epochs >= 1


def test_a_dataset_config_with_a_misspelt_key_is_rejected(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("chunks:\n  - {prefix: a, seconds: 4.0, count: 2, drive_styel: fast}\n")
    with pytest.raises(SimulationError, match="drive_styel"):
        load_config(bad)
