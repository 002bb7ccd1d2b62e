# SPDX-License-Identifier: MIT
"""tools/eval_checkpoint.py --world-scale: a model that reads the motion from the geometry
keeps its estimates when the world is scaled, one that recalls a speed is read 1 / S short."""

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))

from eval_checkpoint import ScaledWorld  # noqa: E402

from cnnslam.lidar.encoding import Encoder  # noqa: E402


class _Fake:
    """push -> (forward motion, variance) from the frame: the mean depth of ring 0 (a geometric
    reading, which grows with the world) or a constant 1 m (a remembered speed)."""

    def __init__(self, geometric: bool) -> None:
        self.geometric = geometric
        self.settings = "hdl64e"  # attributes pass through the wrapper

    def push(self, image):
        d = float(np.exp(image[1, 0]).mean()) if self.geometric else 1.0
        return np.array([d, 0.0, 0.0]), np.full(3, 0.04)


def test_world_scale_keeps_a_geometric_reading_and_shrinks_a_remembered_one():
    enc = Encoder(2)
    az = np.radians(np.arange(-179.5, 180, 1.0))
    xyz = np.c_[8 * np.cos(az), 8 * np.sin(az), np.full(az.size, -1.5)]
    frame = enc.encode(xyz, np.full(az.size, 0.3), np.zeros(az.size, int))
    for s in (0.9, 1.1):
        geo = ScaledWorld(_Fake(True), s)
        t, var = geo.push(frame)
        np.testing.assert_allclose(t, [8.0, 0, 0], rtol=1e-5)  # 8 s m read, divided by s
        np.testing.assert_allclose(var, 0.04 / s**2)
        prior = ScaledWorld(_Fake(False), s)
        np.testing.assert_allclose(prior.push(frame)[0], [1 / s, 0, 0])
        assert geo.settings == "hdl64e"
