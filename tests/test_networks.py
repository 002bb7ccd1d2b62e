# SPDX-License-Identifier: MIT
"""CNN part and regression networks of Sec. III-B: shapes, the split first layer, streaming."""

import numpy as np
import pytest
import torch
import torch.nn.functional as F

from cnnslam.nn.models import RotationModel, TranslationModel
from cnnslam.nn.parts import CnnPart, NetConfig, ResidualConv, gaussian_nll
from cnnslam.nn.regression import OdometryNet

torch.set_num_threads(1)


def test_paper_feature_block_45x8x64():
    cfg = NetConfig()
    assert cfg.feature_shape() == (64, 8, 45)
    part = CnnPart(cfg.channels)
    x = torch.randn(2, 3, 64, 360)
    f = part.frame_features(x)
    assert part.pairs(f[:1], f[1:]).shape == (1, 64, 8, 45)


@pytest.mark.parametrize("rings", [16, 32, 128])
def test_any_ring_count(rings):
    net = OdometryNet(NetConfig(n_rings=rings, channels=[4, 8, 8], hidden=8, n_previous=2))
    mean, log_var = net(torch.randn(3, 3, 3, rings, 360))
    assert mean.shape == log_var.shape == (3, 3)


def test_split_first_layer_equals_six_channel_convolution():
    torch.manual_seed(0)
    part = CnnPart([4, 8])
    cur, old = torch.randn(1, 3, 16, 40), torch.randn(1, 3, 16, 40)
    c1 = part.c1
    w = part.first.weight  # [2*c1, 3, 3, 3]: W_a then W_b
    w6 = torch.cat([w[:c1], w[c1:]], dim=1)  # [c1, 6, 3, 3] on the stacked pair
    ref = F.conv2d(torch.cat([cur, old], 1), w6, part.first_bias, padding=1)
    got = part.pairs(part.frame_features(cur), part.frame_features(old))
    torch.testing.assert_close(got, part.rest(ref))


def _model(kind: str, n: int, cls):
    torch.manual_seed(1)
    net = OdometryNet(NetConfig(kind=kind, n_previous=n, n_rings=16, channels=[4, 8, 8], hidden=16))
    return cls(
        net, {"n_rings": 16, "resolution_deg": 1.0, "height_norm_m": 3.0, "min_depth_m": 1.0}
    )


def test_streaming_matches_predict_and_pair_order():
    model = _model("t", 3, TranslationModel)
    rng = np.random.default_rng(0)
    frames = rng.normal(size=(6, 3, 16, 360)).astype(np.float32)
    outs = [model.push(f) for f in frames]
    assert outs[0] is None and outs[1] is not None and outs[2] is not None
    # Warm-up: the oldest frame fills the missing pairs.
    np.testing.assert_allclose(outs[1][0], model.predict(frames[[0, 0, 0, 1]])[0], rtol=1e-4)
    for n in range(3, 6):
        t, cov = model.predict(frames[n - 3 : n + 1])
        np.testing.assert_allclose(outs[n][0], t, rtol=1e-4, atol=1e-5)
        np.testing.assert_allclose(outs[n][1], cov, rtol=1e-4)
        assert t.shape == (3,) and cov.shape == (3, 3) and (np.diag(cov) > 0).all()
    # The order matters: frames are oldest first, current last.
    t_rev, _ = model.predict(frames[[5, 4, 3, 2]])
    assert not np.allclose(t_rev, model.predict(frames[2:6])[0])
    with pytest.raises(ValueError):
        model.predict(frames[:2])


@pytest.mark.parametrize("kind,cls", [("t", TranslationModel), ("Rt", RotationModel)])
def test_mirror_average_is_the_mean_of_both_views_and_mirror_equivariant(kind, cls):
    from cnnslam.geometry import so3_log

    plain, mirrored = _model(kind, 2, cls), _model(kind, 2, cls)
    mirrored.mirror = True
    rng = np.random.default_rng(2)
    frames = rng.normal(size=(5, 3, 16, 360)).astype(np.float32)
    flipped = np.ascontiguousarray(frames[..., ::-1])

    def vec(out):  # translation, or the rotation vector of a rotation
        return out if out.shape == (3,) else so3_log(out)

    sign = np.array([1.0, -1.0, 1.0]) if cls is TranslationModel else np.array([-1.0, 1.0, -1.0])
    a, va = plain.predict(frames[:3])
    b, vb = plain.predict(flipped[:3])
    m, vm = mirrored.predict(frames[:3])
    assert not np.allclose(vec(a), sign * vec(b), atol=1e-4)  # a random net is not symmetric
    if cls is TranslationModel:  # the mean of the two views, with its variances' mean
        np.testing.assert_allclose(m, (a + sign * b) / 2, rtol=1e-4, atol=1e-6)
        np.testing.assert_allclose(vm, (va + vb) / 2, rtol=1e-4)
    # The averaged estimate of the mirrored frames is the mirror of the estimate.
    np.testing.assert_allclose(
        vec(mirrored.predict(flipped[:3])[0]), sign * vec(m), rtol=1e-4, atol=1e-6
    )
    # Streaming shares the first layer of both views and agrees with predict.
    outs = [mirrored.push(f) for f in frames]
    np.testing.assert_allclose(vec(outs[4][0]), vec(mirrored.predict(frames[2:5])[0]), atol=1e-5)


def test_rotation_model_returns_a_rotation_from_rt_net():
    model = _model("Rt", 1, RotationModel)
    R, cov = model.predict(np.zeros((2, 3, 16, 360), np.float32))
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-9)
    assert cov.shape == (3, 3)
    t, _ = _model("Rt", 1, TranslationModel).predict(np.zeros((2, 3, 16, 360), np.float32))
    assert t.shape == (3,)
    a, b = np.random.default_rng(0).normal(size=(2, 3, 16, 360)).astype(np.float32)
    R2, _ = model.predict_pair(a, b)
    np.testing.assert_allclose(R2, model.predict(np.stack([a, b]))[0], atol=1e-9)
    model3 = _model("R", 3, RotationModel)
    np.testing.assert_allclose(
        model3.predict_pair(a, b)[0], model3.predict(np.stack([a, a, a, b]))[0], atol=1e-9
    )


def test_gaussian_nll_value():
    m, lv, y = torch.zeros(1, 1), torch.log(torch.tensor([[4.0]])), torch.tensor([[2.0]])
    assert float(gaussian_nll(m, lv, y)) == pytest.approx(0.5 * (np.log(4.0) + 1.0))


def test_batch_forward_equals_shared_frame_features():
    """forward() (one 6-channel conv per pair) and the streaming path give the same outputs."""
    torch.manual_seed(2)
    cfg = NetConfig(kind="Rt", n_previous=3, n_rings=16, cols=40, channels=[4, 8], hidden=8)
    net = OdometryNet(cfg)
    net.eval()
    x = torch.randn(2, 4, 3, 16, 40)
    feats = net.cnn.frame_features(x.flatten(0, 1)).unflatten(0, (2, 4))
    for a, b in zip(net(x), net.forward_frame_features(feats), strict=True):
        torch.testing.assert_close(a, b, rtol=1e-4, atol=1e-5)
    with pytest.raises(ValueError, match="expected 4 frames"):
        net(x[:, 1:])


def test_factored_head_at_full_rank_is_the_same_network_and_lower_rank_is_smaller(tmp_path):

    torch.manual_seed(3)
    cfg = NetConfig(n_previous=2, n_rings=16, channels=[4, 8, 8], hidden=12, batch_norm=True)
    net = OdometryNet(cfg).eval()
    x = torch.randn(2, 3, 3, 16, 360)
    full = net.factored(12).eval()  # rank = hidden: W = (U sqrt S)(sqrt S V^T) exactly
    torch.testing.assert_close(full(x)[0], net(x)[0], rtol=1e-4, atol=1e-5)
    small = net.factored(3).eval()
    n_fc = cfg.n_previous * 8 * 2 * 45
    assert small.head[2].weight.shape == (3, n_fc) and small.head[3].weight.shape == (12, 3)
    # The product is W's best rank-3 approximation: its singular values are W's top three.
    W = net.head[2].weight.detach().double()
    P = (small.head[3].weight @ small.head[2].weight).detach().double()
    s_W, s_P = torch.linalg.svdvals(W), torch.linalg.svdvals(P)
    torch.testing.assert_close(s_P[:3], s_W[:3], rtol=1e-4, atol=1e-6)
    assert float(s_P[3:].abs().max()) < 1e-4
    # The factored architecture round-trips through a checkpoint.
    assert _assert_round_trips(small, x, tmp_path / "small.pt").config.fc_rank == 3
    with pytest.raises(ValueError, match="already factored"):
        small.factored(2)
    with pytest.raises(ValueError, match="fc_rank"):
        OdometryNet(NetConfig(n_rings=16, channels=[4, 8, 8], hidden=12, fc_rank=13))


def _set_residual(block: ResidualConv, batch_norm: bool, fill) -> None:
    """Gives a ResidualConv a nonzero residual: fill(tensor) on its BatchNorm scale or kernel."""
    with torch.no_grad():
        fill(block.norm.weight if batch_norm else block.conv.weight)


def _assert_streams_alike(net: OdometryNet, x: torch.Tensor) -> None:
    """Streaming (the split first layer, frame by frame) gives the batch result."""
    model = TranslationModel(net, {"n_rings": 16, "resolution_deg": 1.0})
    frames = x[0].numpy()
    outs = [model.push(f) for f in frames]
    np.testing.assert_allclose(outs[-1][0], model.predict(frames)[0], rtol=1e-4, atol=1e-5)


def _assert_round_trips(net: OdometryNet, x: torch.Tensor, path) -> OdometryNet:
    """The network through a checkpoint file: the same outputs; the loaded one returned."""
    from cnnslam.nn.checkpoint import load_network, save_checkpoint

    save_checkpoint(path, net, {"n_rings": 16})
    back, _ = load_network(path)
    torch.testing.assert_close(back.eval()(x)[0], net.eval()(x)[0])
    return back


@pytest.mark.parametrize("batch_norm", [False, True])
def test_a_deepened_network_gives_its_outputs_until_trained_and_streams_alike(batch_norm, tmp_path):

    torch.manual_seed(5)
    cfg = NetConfig(n_previous=2, n_rings=16, channels=[4, 8, 8], hidden=12, batch_norm=batch_norm)
    net = OdometryNet(cfg).eval()
    deep = net.deepened(2).eval()
    assert deep.config.extra_convs == 2 and deep.config.feature_shape() == (8, 2, 45)
    x = torch.rand(2, 3, 3, 16, 360) * 3
    for a, b in zip(deep(x), net(x), strict=True):
        torch.testing.assert_close(a, b)
    # The new blocks are in use: a nonzero residual changes the outputs.
    _set_residual(deep.cnn.rest[-1], batch_norm, lambda w: w.fill_(0.5))
    assert not torch.allclose(deep(x)[0], net(x)[0])
    # Streaming gives the batch result, and the file round-trips.
    _assert_streams_alike(deep, x)
    assert _assert_round_trips(deep, x, tmp_path / "deep.pt").config.extra_convs == 2
    with pytest.raises(ValueError, match="gain, not lose"):
        deep.deepened(1)
    with pytest.raises(ValueError, match="extra_convs"):
        OdometryNet(NetConfig(n_rings=16, channels=[4, 8, 8], hidden=12, extra_convs=-1))


@pytest.mark.parametrize("batch_norm", [False, True])
def test_mid_convs_go_before_the_last_convolution_and_keep_a_deep_networks_outputs(batch_norm):
    torch.manual_seed(6)
    cfg = NetConfig(n_previous=2, n_rings=16, channels=[4, 8, 8], hidden=12, batch_norm=batch_norm)
    net = OdometryNet(cfg).deepened(extra_convs=1)
    # A trained extra block: the remapped keys must carry it.
    _set_residual(net.cnn.rest[-1], batch_norm, lambda w: w.normal_(0.0, 0.3))
    net.eval()
    deep = net.deepened(mid_convs=2).eval()
    assert (deep.config.extra_convs, deep.config.mid_convs) == (1, 2)
    # At width 8 (the middle one), after the second pooling and before the last convolution.
    mids = [m for m in deep.cnn.rest if isinstance(m, ResidualConv)]
    assert [m.conv.in_channels for m in mids] == [8, 8, 8]
    assert isinstance(deep.cnn.rest[deep.cnn.mid_start - 1], torch.nn.MaxPool2d)
    assert isinstance(deep.cnn.rest[deep.cnn.mid_start + 2], torch.nn.Conv2d)
    x = torch.rand(2, 3, 3, 16, 360) * 3
    torch.testing.assert_close(deep(x)[0], net(x)[0])
    _set_residual(deep.cnn.rest[deep.cnn.mid_start], batch_norm, lambda w: w.fill_(0.5))
    assert not torch.allclose(deep(x)[0], net(x)[0])
    _assert_streams_alike(deep, x)
    with pytest.raises(ValueError, match="gain, not lose"):
        deep.deepened(mid_convs=1)
    with pytest.raises(ValueError, match="gain, not lose"):
        deep.deepened()
    with pytest.raises(ValueError, match="mid_convs need two"):
        OdometryNet(NetConfig(n_rings=16, channels=[8], hidden=12, mid_convs=1))


def _trained_like(net: OdometryNet, seed: int) -> OdometryNet:
    """Random nonzero weights and BatchNorm statistics everywhere, as after training."""
    gen = torch.Generator().manual_seed(seed)
    with torch.no_grad():
        for name, t in net.state_dict().items():
            if t.is_floating_point():
                r = torch.rand(t.shape, generator=gen)
                t.copy_(0.5 + r if name.endswith(("running_var", "norm.weight")) else r - 0.5)
    return net
