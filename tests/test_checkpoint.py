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
from cnnslam.training.export import export_checkpoint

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


def test_old_checkpoints_load_without_their_retired_options_and_others_are_refused(tmp_path):
    """A stored network config may hold options this version no longer has: at the values
    that made them do nothing they are dropped on loading, otherwise the file is refused."""
    import json

    net = _net(n_previous=1)
    p = tmp_path / "old.pt"
    save_checkpoint(p, net, ENC)
    blob = torch.load(p, weights_only=True)
    old = {**json.loads(blob["net_config"]), "linear_depth_m": 0.0, "column_stride": 1}
    torch.save({**blob, "net_config": json.dumps(old)}, p)
    loaded, ckpt = load_network(p)
    assert "linear_depth_m" not in ckpt.net_config and loaded.config == net.config
    torch.save({**blob, "net_config": json.dumps({**old, "filled_mask": True})}, p)
    with pytest.raises(CheckpointError, match="filled_mask=True, an option this version"):
        load_network(p)


@pytest.mark.parametrize("kind", ["regression", "classifier"])
def test_export_writes_float16_weights_of_either_network(tmp_path, kind):
    """export_checkpoint(half=True) on a regression network and on a rotation classifier: the
    file loads, holds float16 weights, the recipe and no optimizer, and gives nearly the same
    outputs, by as much as it reports."""
    torch.manual_seed(0)
    if kind == "regression":
        net, enc = _net(n_previous=1), ENC
        inputs = (torch.rand(2, 2, 3, 16, 360) * 3,)
    else:
        net = Comparator(ClassifierConfig(n_rings=16, cols=1800, n_classes=5, max_deg=0.5))
        enc = {**ENC, "resolution_deg": 0.2}
        inputs = (torch.rand(2, 3, 16, 1800) * 3, torch.rand(2, 5, 3, 16, 1800) * 3)
    src, dst = tmp_path / "last.pt", tmp_path / "shipped.pt"
    save_checkpoint(src, net, enc, {"epoch": 1}, optimizer={"state": {}})
    out = export_checkpoint(src, dst, recipe="recipes/x.yaml", half=True)
    assert out.rank_change is None and 0 < out.half_change < 0.05
    blob = torch.load(dst, weights_only=True)
    assert "optimizer" not in blob
    assert all(
        v.dtype == torch.float16 for v in blob["state_dict"].values() if v.is_floating_point()
    )
    loaded, ckpt = load_network(dst)
    assert ckpt.meta["recipe"] == "recipes/x.yaml" and ckpt.meta["weights_dtype"] == "float16"
    assert ckpt.meta["exported_from"] == str(src) and ckpt.encoder == enc
    with torch.no_grad():
        a, b = net.eval()(*inputs), loaded.float().eval()(*inputs)
    a, b = (a[0], b[0]) if isinstance(a, tuple) else (a, b)
    torch.testing.assert_close(b, a, atol=0.05, rtol=0.01)


def test_export_deepens_and_factors_a_regression_network_and_refuses_a_classifier(tmp_path):
    """extra_convs and mid_convs: the new convolutions the identity, so the same outputs
    (float32: the float16 flag of the source dropped); fc_rank: the factored layer, its change
    reported; a classifier or a shrinking network is a one-line CheckpointError."""
    torch.manual_seed(1)
    net = _net(n_previous=2, batch_norm=True)
    src, dst = tmp_path / "last.pt", tmp_path / "deep.pt"
    save_checkpoint(src, net, ENC, {"epoch": 1, "weights_dtype": "float16"})
    out = export_checkpoint(src, dst, extra_convs=2, mid_convs=1)
    deep, ckpt = load_network(dst)
    assert (deep.config.extra_convs, deep.config.mid_convs) == (2, 1) and out.rank_change is None
    assert "weights_dtype" not in ckpt.meta
    x = torch.rand(2, 3, 3, 16, 360) * 3
    with torch.no_grad():
        torch.testing.assert_close(deep.eval()(x)[0], net.eval()(x)[0])
    out = export_checkpoint(dst, tmp_path / "small.pt", fc_rank=4)
    small, _ = load_network(tmp_path / "small.pt")
    assert small.config.fc_rank == 4 and out.rank_change > 0
    with pytest.raises(CheckpointError, match="gain, not lose"):
        export_checkpoint(dst, tmp_path / "x.pt", extra_convs=1)
    cls = Comparator(ClassifierConfig(n_rings=16, cols=1800, n_classes=5, max_deg=0.5))
    save_checkpoint(src, cls, {**ENC, "resolution_deg": 0.2}, {"epoch": 1})
    with pytest.raises(CheckpointError, match="for regression networks"):
        export_checkpoint(src, tmp_path / "x.pt", fc_rank=4)
    assert not (tmp_path / "x.pt").exists()
