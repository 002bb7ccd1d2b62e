# SPDX-License-Identifier: MIT
"""tools/probe_far_pairs.py: the ridge probe finds a residual that the codes explain, the codes
of the pairs it is given only, and the probe reads a network's own estimate exactly."""

import sys
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))

import probe_far_pairs as probe  # noqa: E402

from cnnslam.nn.checkpoint import save_checkpoint  # noqa: E402
from cnnslam.nn.parts import NetConfig  # noqa: E402
from cnnslam.nn.regression import OdometryNet  # noqa: E402


def _drives(rng, A, n_drives, frames=60):
    """Residuals linear in the codes of pair 3 alone: pairs 1-2 cannot explain them."""
    code = A.shape[0]
    out = []
    for _ in range(n_drives):
        est = rng.normal(size=(frames, 3))
        codes = rng.normal(size=(frames, 3, code))
        y = est + 0.1 * codes[:, 2] @ A
        out.append((np.arange(frames), est, codes, y))
    return out


def test_ridge_probe_explains_the_residual_only_with_the_pairs_that_hold_it():
    rng = np.random.default_rng(0)
    A = rng.normal(size=(4, 3))
    drives, held_out = _drives(rng, A, 8), _drives(rng, A, 2)
    own = probe.frame_error(held_out, lambda est, codes: est)
    with_far = probe.frame_error(held_out, probe.fit(drives, 3, 1e-3))
    without = probe.frame_error(held_out, probe.fit(drives, 2, 1e-3))
    assert with_far < 1e-4 < 0.9 * own < without  # pairs 1-2 only: no better than none


def test_probe_estimate_is_the_networks_own(tmp_path):
    torch.manual_seed(0)
    cfg = NetConfig(kind="t", n_previous=2, n_rings=8, cols=360, channels=[4, 8, 8], hidden=8)
    net = OdometryNet(cfg).eval()
    path = tmp_path / "t.pt"
    save_checkpoint(path, net, {"n_rings": 8, "resolution_deg": 1.0}, {})
    p = probe.Probe(str(path), 4, threads=1)
    frames = torch.rand(3, 5, 3, 8, 360)
    est, codes = p(frames)
    with torch.no_grad():
        mean = net(frames[:, -3:])[0].numpy()
    np.testing.assert_allclose(est, mean, atol=1e-5)
    assert codes.shape == (3, 4, 2 * cfg.hidden)  # unfactored: the layer's own outputs per pair
