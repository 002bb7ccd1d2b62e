# SPDX-License-Identifier: MIT
"""Checkpoints: round trip, weights_only loading, and one-line errors for bad files."""

import numpy as np
import pytest
import torch

from cnnslam.errors import CheckpointError
from cnnslam.nn.checkpoint import load_checkpoint, load_network, save_checkpoint
from cnnslam.nn.classification import ClassifierConfig, Comparator
from cnnslam.nn.models import ClassifierRotationModel, RotationModel, TranslationModel
from cnnslam.nn.parts import NetConfig
from cnnslam.nn.regression import OdometryNet

torch.set_num_threads(1)
ENC = {"n_rings": 16, "resolution_deg": 1.0, "height_norm_m": 3.0, "min_depth_m": 1.0}


def _net(**kw):
    torch.manual_seed(0)
    return OdometryNet(NetConfig(n_rings=16, channels=[4, 8], hidden=8, **kw))


def test_round_trip_and_plain_weights_only_load(tmp_path):
    net = _net(n_previous=2)
    p = tmp_path / "m.pt"
    save_checkpoint(p, net, ENC, {"epoch": 3})
    blob = torch.load(p, weights_only=True)  # plain dict of tensors and strings
    assert isinstance(blob["net_config"], str)
    ckpt = load_checkpoint(p)
    assert ckpt.meta == {"epoch": 3} and ckpt.encoder == ENC
    loaded, _ = load_network(p)
    x = torch.randn(1, 3, 3, 16, 360)
    torch.testing.assert_close(loaded(x), net.eval()(x))
    model = TranslationModel.load(p)
    assert model.n_previous == 2 and model.encoder().shape == (3, 16, 360)
    assert not list(tmp_path.glob(".*tmp"))  # atomic save left no temporary behind


def test_wrong_architecture_is_a_checkpoint_error(tmp_path):
    p = tmp_path / "m.pt"
    save_checkpoint(p, _net(), ENC)
    ckpt = load_checkpoint(p)
    from cnnslam.nn.checkpoint import load_weights

    with pytest.raises(CheckpointError, match="architecture mismatch") as e:
        load_weights(_net(n_previous=3), ckpt.state_dict, str(p))
    assert "\n" not in str(e.value)
    with pytest.raises(CheckpointError, match="missing"):
        load_weights(torch.nn.Linear(2, 2), ckpt.state_dict)
    with pytest.raises(CheckpointError, match="CNN-t"):
        RotationModel.load(p)


def test_corrupted_truncated_and_missing_files(tmp_path):
    p = tmp_path / "m.pt"
    save_checkpoint(p, _net(), ENC)
    data = p.read_bytes()
    bad = tmp_path / "trunc.pt"
    bad.write_bytes(data[: len(data) // 2])
    for path in (bad, tmp_path / "nope.pt"):
        with pytest.raises(CheckpointError) as e:
            load_checkpoint(path)
        assert "\n" not in str(e.value)
    junk = tmp_path / "junk.pt"
    junk.write_bytes(b"not a checkpoint at all")
    with pytest.raises(CheckpointError):
        TranslationModel.load(junk)
    other = tmp_path / "other.pt"
    torch.save({"w": torch.zeros(2)}, other)
    with pytest.raises(CheckpointError, match="not a cnnslam checkpoint"):
        load_checkpoint(other)


def test_classifier_checkpoint(tmp_path):
    cfg = ClassifierConfig(axis="z", n_rings=16, cols=1800, channels=[4, 8], n_classes=5)
    p = tmp_path / "yaw.pt"
    save_checkpoint(p, Comparator(cfg), {**ENC, "resolution_deg": 0.2})
    model = ClassifierRotationModel.load([p])
    assert set(model.nets) == {"z"} and model.encoder().cols == 1800
    with pytest.raises(CheckpointError):
        TranslationModel.load(p)
    np.testing.assert_equal(model.nets["z"].config.n_classes, 5)
