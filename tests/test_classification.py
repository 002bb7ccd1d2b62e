# SPDX-License-Identifier: MIT
"""Rotation classifier of Sec. III-C: classes, window estimate (Eqs. 14-15), comparator, model."""

import numpy as np
import pytest
import torch

from cnnslam.geometry import rot_z
from cnnslam.lidar.encoding import Encoder, rotated_encodings
from cnnslam.nn.classification import (
    PAPER_CLASSES,
    ClassifierConfig,
    Comparator,
    class_of,
    window_estimate,
)
from cnnslam.nn.models import ClassifierRotationModel

torch.set_num_threads(1)


def test_paper_classes_are_0p2_degree_bins():
    half, n = PAPER_CLASSES["x"]
    a = np.degrees(ClassifierConfig(axis="x", max_deg=half, n_classes=n).angles_rad())
    np.testing.assert_allclose(a, np.arange(-1.2, 1.21, 0.2), atol=1e-9)
    z = np.degrees(ClassifierConfig(axis="z", max_deg=5.6, n_classes=56).angles_rad())
    assert len(z) == 56 and z[0] == pytest.approx(-5.5) and np.diff(z) == pytest.approx(0.2)
    cfg = ClassifierConfig(axis="x", max_deg=1.3, n_classes=13)
    assert class_of(np.radians(0.25), cfg) == 7 and class_of(np.radians(9.0), cfg) == 12


def test_window_estimate_hand_made():
    angles = np.array([-2.0, -1.0, 0.0, 1.0, 2.0])
    p = np.array([0.0, 0.2, 0.6, 0.2, 0.0])
    a, s = window_estimate(p, angles, window=3)
    assert a == pytest.approx(0.0)
    assert s == pytest.approx(np.sqrt(0.4 + 1 / 12))
    p = np.array([0.0, 0.0, 0.5, 0.3, 0.2])
    assert window_estimate(p, angles, window=1)[0] == 0.0  # plain arg-max
    assert window_estimate(p, angles, window=3)[0] == pytest.approx(0.3 / 0.8)
    # Window clipped at the edge.
    p = np.array([0.1, 0.0, 0.0, 0.3, 0.6])
    assert window_estimate(p, angles, window=3)[0] == pytest.approx((0.3 + 1.2) / 0.9)


def test_comparator_scores_every_candidate_with_shared_weights():
    cfg = ClassifierConfig(n_rings=16, cols=1800, channels=[4, 8], n_classes=5, max_deg=0.5)
    net = Comparator(cfg).eval()
    prev, cands = torch.randn(2, 3, 16, 1800), torch.randn(2, 5, 3, 16, 1800)
    s = net(prev, cands)
    assert s.shape == (2, 5)
    # A candidate's score does not depend on the other candidates.
    torch.testing.assert_close(net(prev, cands[:, 2:3])[:, 0], s[:, 2])
    # The split first layer is one convolution of the 6-channel pair [candidate | previous].
    w, c1 = net.first.weight, net.c1
    w6 = torch.cat([w[:c1], w[c1:]], dim=1)
    with torch.no_grad():
        x = torch.cat([cands[:, 3], prev], dim=1)
        z = torch.nn.functional.conv2d(x, w6, net.first_bias, stride=(1, 3), padding=(1, 4))
        torch.testing.assert_close(net.score(net.rest(z))[:, 0], s[:, 3], atol=1e-5, rtol=1e-4)


def test_sector_pooling_sees_where_a_feature_lies():
    """sectors = 1 pools the whole matrix: the score cannot tell at which azimuth a feature lies,
    so turning both frames together (by a multiple of the network's horizontal stride, 96
    columns) leaves it unchanged. With 4 sectors the same turn changes it."""
    torch.manual_seed(0)
    prev, cands = 0.1 * torch.randn(1, 3, 16, 1800), 0.1 * torch.randn(1, 3, 3, 16, 1800)
    prev[..., 100:300] += 3.0  # one structure in the first sector
    cands[..., 100:300] += 3.0
    change = {}
    for sectors in (1, 4):
        cfg = ClassifierConfig(
            n_rings=16, cols=1800, channels=[4, 8], n_classes=3, max_deg=0.3, sectors=sectors
        )
        torch.manual_seed(10)
        net = Comparator(cfg).eval()
        assert net.score[0].in_features == 8 * sectors
        with torch.no_grad():
            a, b = net(prev, cands), net(prev.roll(960, -1), cands.roll(960, -1))
        change[sectors] = float((a - b).abs().max())
    assert change[1] < 1e-4 and change[4] > 100 * change[1], change
    with pytest.raises(ValueError, match="bad classifier config"):
        Comparator(ClassifierConfig(sectors=0))


def test_classifier_model_predicts_a_rotation():
    enc = Encoder(16, 0.2)
    cfg = ClassifierConfig(axis="z", n_rings=16, channels=[4, 8], n_classes=5, max_deg=0.5)
    model = ClassifierRotationModel({"z": Comparator(cfg)}, enc.settings.to_dict())
    rng = np.random.default_rng(0)
    xyz = rng.uniform(-20, 20, (3000, 3))
    inten, ring = rng.random(3000), rng.integers(0, 16, 3000)
    assert model.push(xyz, inten, ring) is None
    R, cov = model.push(xyz @ rot_z(0.003).T, inten, ring)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-9)
    assert cov[0, 0] == pytest.approx(0.1**2) and 0 < cov[2, 2] < np.radians(1.0) ** 2


def test_yaw_candidates_are_column_shifts_of_the_fine_matrix():
    enc = Encoder(8, 0.2)
    rng = np.random.default_rng(3)
    az = (np.floor(rng.uniform(0, 1800, 4000)) + 0.5) * 0.2 - 180  # cone centres
    xyz = np.c_[10 * np.cos(np.radians(az)), 10 * np.sin(np.radians(az)), rng.normal(0, 1, 4000)]
    inten, ring = rng.random(4000), rng.integers(0, 8, 4000)
    angles = np.radians([-0.4, 0.0, 0.6])
    cands = rotated_encodings(enc, xyz, inten, ring, "z", angles)
    for k, a in enumerate(angles):
        np.testing.assert_allclose(cands[k], enc.encode(xyz @ rot_z(a).T, inten, ring), atol=1e-4)


def test_half_cone_yaw_candidates_reencode_once_then_shift():
    enc = Encoder(4, 0.2)
    rng = np.random.default_rng(4)
    xyz = rng.uniform(-20, 20, (3000, 3))
    inten, ring = rng.random(3000), rng.integers(0, 4, 3000)
    angles = np.radians([-5.5, 0.1, 0.3])  # the paper's 56-class centres sit between cones
    cands = rotated_encodings(enc, xyz, inten, ring, "z", angles)
    for k, a in enumerate(angles):
        np.testing.assert_allclose(cands[k], enc.encode(xyz @ rot_z(a).T, inten, ring), atol=1e-4)
