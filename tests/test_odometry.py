# SPDX-License-Identifier: MIT
"""Odometry.step on stand-ins with known answers: the CNN-t's steps, gaps of missing sweeps."""

from __future__ import annotations

import numpy as np

from cnnslam.graph import PoseGraph
from cnnslam.lidar.encoding import Encoder
from cnnslam.odometry import Odometry, RotationSource
from cnnslam.types import Scan

NS = 1_000_000_000


class StepCnn:
    """A stand-in CNN-t that reads every step as 1 m forward with a 2 cm sigma."""

    n_previous = 1

    def __init__(self) -> None:
        self.pushed = 0

    def encoder(self):
        return Encoder(n_rings=4)

    def push(self, image):
        self.pushed += 1
        return None if self.pushed == 1 else (np.array([1.0, 0.0, 0.0]), np.eye(3) * 0.02**2)


def _scan(t_s: float) -> Scan:
    rng = np.random.default_rng(0)
    xyz = rng.uniform(-20, 20, (500, 3)).astype(np.float32)
    return Scan(int(t_s * NS), xyz, np.zeros(500, np.float32), ring=rng.integers(0, 4, 500))


def _odometry(warnings: list) -> Odometry:
    rotations = RotationSource(imu=None, networks=None, warn=warnings.append)
    return Odometry(PoseGraph(), StepCnn(), rotations, warn=warnings.append)


def test_each_step_is_the_cnn_translation():
    warnings: list = []
    odo = _odometry(warnings)
    steps = [odo.step(_scan(0.1 * k)) for k in range(4)]
    assert steps[0].motion is None
    for s in steps[1:]:
        np.testing.assert_allclose(s.motion[:3, 3], [1.0, 0.0, 0.0])
        assert s.rotation_source == "constant-velocity"  # no IMU, no networks
    np.testing.assert_allclose(steps[-1].pose[:3, 3], [3.0, 0.0, 0.0])
    assert not warnings


def test_a_gap_of_missing_sweeps_takes_constant_velocity():
    warnings: list = []
    odo = _odometry(warnings)
    for t in (0.0, 0.1, 0.2):
        odo.step(_scan(t))
    gap = odo.step(_scan(0.5))  # two sweeps missing: 0.3 s at 10 m/s, not the CNN's 1 m
    np.testing.assert_allclose(gap.motion[:3, 3], [3.0, 0.0, 0.0])
    assert any("sweeps missing" in w for w in warnings)
    after = odo.step(_scan(0.6))  # one sweep again: the CNN-t's step
    np.testing.assert_allclose(after.motion[:3, 3], [1.0, 0.0, 0.0])
