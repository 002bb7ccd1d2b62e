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


@pytest.mark.parametrize("kind", ["regression", "classifier"])
def test_export_tool_writes_float16_weights_of_either_network(tmp_path, kind):
    """tools/export_model.py --half on a regression network and on a rotation classifier: the
    shipped file loads, holds float16 weights and the recipe, and gives nearly the same outputs."""
    torch.manual_seed(0)
    if kind == "regression":
        net, enc = _net(n_previous=1), ENC
        inputs = (torch.rand(2, 2, 3, 16, 360) * 3,)
    else:
        net = Comparator(ClassifierConfig(n_rings=16, cols=1800, n_classes=5, max_deg=0.5))
        enc = {**ENC, "resolution_deg": 0.2}
        inputs = (torch.rand(2, 3, 16, 1800) * 3, torch.rand(2, 5, 3, 16, 1800) * 3)
    src, dst = tmp_path / "last.pt", tmp_path / "shipped.pt"
    save_checkpoint(src, net, enc, {"epoch": 1})
    done = _export(src, dst, "--half", "--recipe", "configs/x.yaml")
    assert done.returncode == 0, done.stderr
    blob = torch.load(dst, weights_only=True)
    assert all(
        v.dtype == torch.float16 for v in blob["state_dict"].values() if v.is_floating_point()
    )
    loaded, ckpt = load_network(dst)
    assert ckpt.meta["recipe"] == "configs/x.yaml" and ckpt.meta["weights_dtype"] == "float16"
    with torch.no_grad():
        a, b = net.eval()(*inputs), loaded.float().eval()(*inputs)
    a, b = (a[0], b[0]) if isinstance(a, tuple) else (a, b)
    torch.testing.assert_close(b, a, atol=0.05, rtol=0.01)


def test_export_tool_grows_a_regression_network_and_refuses_to_shrink_it(tmp_path):
    """--n-previous 3 on an N = 1 file: an N = 3 network with the old outputs (float32, so the
    float16 flag of the source is dropped); --n-previous on a classifier or to a smaller N fails."""
    torch.manual_seed(1)
    net = _net(n_previous=1)
    src, dst = tmp_path / "last.pt", tmp_path / "n3.pt"
    save_checkpoint(src, net, ENC, {"epoch": 1, "weights_dtype": "float16"})
    done = _export(src, dst, "--n-previous", "3")
    assert done.returncode == 0, done.stderr
    grown, ckpt = load_network(dst)
    assert grown.config.n_previous == 3 and "weights_dtype" not in ckpt.meta
    x = torch.rand(2, 4, 3, 16, 360) * 3
    with torch.no_grad():
        torch.testing.assert_close(grown.eval()(x)[0], net.eval()(x[:, 2:])[0])
    done = _export(dst, dst, "--n-previous", "2")  # 3 -> 2
    assert done.returncode != 0 and "grow, not shrink" in done.stderr
    cls = Comparator(ClassifierConfig(n_rings=16, cols=1800, n_classes=5, max_deg=0.5))
    save_checkpoint(src, cls, {**ENC, "resolution_deg": 0.2}, {"epoch": 1})
    done = _export(src, dst, "--n-previous", "3")
    assert done.returncode != 0 and "for regression networks" in done.stderr


def test_export_tool_gives_a_network_a_column_stride_and_its_encoder_the_finer_columns(tmp_path):
    """--column-stride 2: 720 columns of 0.5 deg in the file's network and encoder, the old
    outputs on the mean of each two columns; then --filled-mask, the outputs kept."""
    torch.manual_seed(2)
    net = _net(n_previous=1)
    src, dst = tmp_path / "last.pt", tmp_path / "fine.pt"
    save_checkpoint(src, net, ENC, {"epoch": 1})
    done = _export(src, dst, "--column-stride", "2")
    assert done.returncode == 0, done.stderr
    fine, ckpt = load_network(dst)
    assert (fine.config.cols, fine.config.column_stride) == (720, 2)
    assert ckpt.encoder["resolution_deg"] == ENC["resolution_deg"] / 2
    x = torch.rand(2, 2, 3, 16, 720) * 3
    with torch.no_grad():
        a, b = fine.eval()(x)[0], net.eval()(x.unflatten(-1, (360, 2)).mean(-1))[0]
    torch.testing.assert_close(a, b, atol=1e-5, rtol=1e-5)
    done = _export(dst, tmp_path / "again.pt", "--column-stride", "2")
    assert done.returncode != 0 and "column stride already" in done.stderr
    # --filled-mask on top: the mask's kernel zero, the same outputs.
    masked = tmp_path / "masked.pt"
    done = _export(dst, masked, "--filled-mask")
    assert done.returncode == 0, done.stderr
    net2, _ = load_network(masked)
    assert net2.config.filled_mask and net2.config.column_stride == 2
    with torch.no_grad():
        torch.testing.assert_close(net2.eval()(x)[0], a)


def test_export_tool_widens_a_network_and_names_a_bad_width(tmp_path):
    """--widths 6 8: the first convolution 6 wide, the outputs kept; a narrower width or a
    changed last one fails with the reason and no file."""
    net = _net(n_previous=2, batch_norm=True)
    src, dst = tmp_path / "last.pt", tmp_path / "wide.pt"
    save_checkpoint(src, net, ENC, {"epoch": 1})
    done = _export(src, dst, "--widths", "6", "8")
    assert done.returncode == 0, done.stderr
    wide, _ = load_network(dst)
    assert wide.config.channels == [6, 8] and wide.cnn.first.out_channels == 12
    x = torch.rand(2, 3, 3, 16, 360) * 3
    with torch.no_grad():
        torch.testing.assert_close(wide.eval()(x)[0], net.eval()(x)[0], atol=1e-5, rtol=1e-4)
    for bad in (["3", "8"], ["6", "12"]):
        out = tmp_path / "bad.pt"
        done = _export(src, out, "--widths", *bad)
        assert done.returncode != 0 and "none narrower, and the last (8) kept" in done.stderr
        assert "Traceback" not in done.stderr and not out.exists()


def _export(src, dst, *flags):
    """tools/export_model.py SRC DST FLAGS in a fresh interpreter."""
    return _tool("export_model.py", src, dst, *flags)


def test_average_tool_writes_the_weighted_mean_and_refuses_other_architectures(tmp_path):
    """tools/average_weights.py A B --weights 1 3: every float tensor 0.25 A + 0.75 B (BatchNorm
    step counts A's), the sources in the meta; a file of another network or bad weights fail."""
    a, b = _net(n_previous=1, batch_norm=True), _net(n_previous=1, batch_norm=True)
    torch.manual_seed(5)
    for p in b.parameters():
        p.data.add_(torch.randn_like(p))
    b.state_dict()[next(k for k in b.state_dict() if k.endswith("num_batches_tracked"))].fill_(7)
    pa, pb, out = tmp_path / "a.pt", tmp_path / "b.pt", tmp_path / "soup.pt"
    save_checkpoint(pa, a, ENC, {"epoch": 1})
    save_checkpoint(pb, b, ENC, {"epoch": 2})
    done = _tool("average_weights.py", pa, pb, "-o", out, "--weights", "1", "3")
    assert done.returncode == 0, done.stderr
    soup, ckpt = load_network(out)
    sa, sb = a.state_dict(), b.state_dict()
    for k, v in soup.state_dict().items():
        want = 0.25 * sa[k] + 0.75 * sb[k] if v.is_floating_point() else sa[k]
        torch.testing.assert_close(v, want, rtol=1e-6, atol=1e-6)
    assert ckpt.meta["weights"] == [1.0, 3.0] and ckpt.meta["averaged_from"] == [str(pa), str(pb)]
    other = tmp_path / "n2.pt"
    save_checkpoint(other, _net(n_previous=2, batch_norm=True), ENC, {})
    done = _tool("average_weights.py", pa, other, "-o", tmp_path / "x.pt")
    assert done.returncode != 0 and "another architecture" in done.stderr
    done = _tool("average_weights.py", pa, pb, "-o", tmp_path / "x.pt", "--weights", "1", "-1")
    assert done.returncode != 0 and "non-negative" in done.stderr
    assert not (tmp_path / "x.pt").exists()


def _tool(name, *args):
    """tools/NAME ARGS in a fresh interpreter."""
    import subprocess
    import sys
    from pathlib import Path

    tool = Path(__file__).resolve().parents[1] / "tools" / name
    cmd = [sys.executable, str(tool), *map(str, args)]
    return subprocess.run(cmd, capture_output=True, text=True)
