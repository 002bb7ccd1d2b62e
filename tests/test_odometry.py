# SPDX-License-Identifier: MIT
"""Odometry.step on stand-ins with known answers: the CNN-t's steps, gaps of missing sweeps."""

from __future__ import annotations

import numpy as np
from conftest import StepCnn

from cnnslam.graph import PoseGraph
from cnnslam.odometry import Odometry, RotationSource
from cnnslam.types import Scan

NS = 1_000_000_000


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


class FakeRegistration:
    """A stand-in registration that measures every step as step_m (0.9 m) forward, blind along
    x (degenerate) on the steps in `blind`, rejected on those in `rejected`."""

    def __init__(self, blind=(), rejected=(), step_m: float = 0.9) -> None:
        self.blind, self.rejected, self.step_m = set(blind), set(rejected), step_m
        self.k, self.pose, self.last_rejection = 0, np.eye(4), None
        self.sparse = ""  # every scan holds enough points

    def register(self, xyz, guess):
        self.prepare(xyz)
        return self.align(guess)

    def prepare(self, xyz) -> int:
        self.k += 1
        return int(self.k - 1 in self.blind)

    def align(self, guess):
        from cnnslam.registration import Registered, without_directions

        step = self.k - 1
        if step == 0 or step in self.rejected:
            self.last_rejection = "few points matched the local map" if step else None
            return None
        self.last_rejection = None
        T = self.pose.copy()
        T[0, 3] += self.step_m
        weak = np.eye(3)[:, :1] if step in self.blind else np.zeros((3, 0))
        info = without_directions(np.eye(6) * 1e8, weak)
        return Registered(T, info, 1.0, weak.shape[1], weak)

    def update(self, T) -> None:
        self.pose = T

    def restart(self, first, xyz) -> None:
        pass


def test_the_cnn_is_asked_only_where_the_registration_cannot_fix_the_step():
    warnings: list = []
    cnn = StepCnn()
    rotations = RotationSource(imu=None, networks=None, warn=warnings.append)
    reg = FakeRegistration(blind={3}, rejected={5})
    odo = Odometry(PoseGraph(), cnn, rotations, registration=reg, warn=warnings.append)
    steps = [odo.step(_scan(0.1 * k)) for k in range(7)]
    x = [s.motion[0, 3] for s in steps[1:]]
    # the registration's 0.9 m where it sees, the CNN-t's 1 m along the blind axis and where
    # the registration was rejected (its stream refilled with the frame before: two pushes)
    np.testing.assert_allclose(x, [0.9, 0.9, 1.0, 0.9, 1.0, 0.9], atol=0.005)
    assert odo.cnn_steps == 2 and cnn.pushed == 4
    assert [s.rotation_source for s in steps[1:]].count("registration") == 5  # no IMU
    assert any("rejected" in w for w in warnings)


class RecordingRegistration(FakeRegistration):
    """FakeRegistration that keeps every sweep it was given, and can be given one ahead."""

    def __init__(self, **kw) -> None:
        super().__init__(**kw)
        self.given: list[np.ndarray] = []

    def prepare(self, xyz) -> int:
        self.given.append(np.array(xyz))
        return super().prepare(xyz)

    def post_prepare(self, xyz) -> None:
        self._ahead = self.prepare(xyz)

    def prepared(self) -> int:
        return self._ahead


def test_a_sweep_prepared_ahead_is_the_one_its_step_would_prepare():
    """prepare_next de-skews the next sweep by the prediction its step then uses: the same
    sweeps reach the registration and the same poses come out as without it."""

    def scans():
        rng = np.random.default_rng(1)
        for k in range(6):
            xyz = rng.uniform(-20, 20, (300, 3)).astype(np.float32)
            t = np.linspace(-0.1, 0.0, 300).astype(np.float32)  # a sweep ending at its stamp
            ring = rng.integers(0, 4, 300)
            yield Scan(int(0.1 * k * NS), xyz, np.zeros(300, np.float32), ring=ring, point_time=t)

    runs = []
    for ahead in (False, True):
        rotations = RotationSource(imu=None, networks=None, warn=lambda w: None)
        reg = RecordingRegistration(blind={3})
        odo = Odometry(PoseGraph(), StepCnn(), rotations, registration=reg)
        listed = list(scans())
        poses = []
        for k, scan in enumerate(listed):
            poses.append(odo.step(scan).pose)
            if ahead and k + 1 < len(listed):
                odo.prepare_next(listed[k + 1])
        runs.append((reg.given, np.stack(poses), odo.cnn_steps))
    (given0, poses0, cnn0), (given1, poses1, cnn1) = runs
    assert len(given0) == len(given1) == 6 and cnn0 == cnn1 == 1
    assert not np.allclose(given0[3], list(scans())[3].xyz)  # de-skewed: moved points
    for a, b in zip(given0, given1, strict=True):
        np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(poses0, poses1)


def test_a_start_at_rest_holds_the_pose_until_the_imu_feels_the_push():
    """The IMU stands still for 2 s, then pushes forward: a CNN-t reading 0.1 m of noise a
    step is not taken while at rest, and its 1 m steps are once the car moves."""
    from cnnslam.config import ImuConfig
    from cnnslam.imu import imu_rotations
    from cnnslam.types import ImuSamples

    t = np.arange(0.0, 4.0, 0.01)
    accel = np.tile([0.0, 0.0, 9.80665], (len(t), 1))
    accel[t >= 2.05, 0] += 2.0
    imu = ImuSamples((t * NS).astype(np.int64), np.zeros((len(t), 3)), accel)

    class NoisyCnn(StepCnn):
        def push(self, image):
            out = super().push(image)
            return out if out is None or self.pushed > 21 else (out[0] * 0.1, out[1])

    rotations = RotationSource(imu=imu_rotations(ImuConfig(), imu))
    odo = Odometry(PoseGraph(), NoisyCnn(), rotations, use_gravity=False)
    steps = [odo.step(_scan(0.1 * k)) for k in range(25)]
    assert all(np.allclose(s.motion, np.eye(4)) for s in steps[1:20])
    assert all(s.motion[0, 3] > 0.09 for s in steps[21:])


def test_in_a_corridor_the_imu_velocity_holds_the_blind_axis():
    """10 m/s down a corridor whose walls leave x blind from step 4 on; the CNN-t reads 0.8 m a
    step there. With velocity states the IMU keeps the 1 m steps the registration saw first;
    with rotations alone the CNN-t's 0.8 m hold."""
    from cnnslam.config import ImuConfig
    from cnnslam.imu import imu_rotations
    from cnnslam.types import ImuSamples

    t = np.arange(0.0, 2.0, 0.01)
    imu = ImuSamples(
        (t * NS).astype(np.int64), np.zeros((len(t), 3)), np.tile([0.0, 0.0, 9.80665], (len(t), 1))
    )

    class SlowCnn(StepCnn):
        def push(self, image):
            out = super().push(image)
            return None if out is None else (out[0] * 0.8, out[1])

    steps = {}
    for preintegration in (True, False):
        rotations = RotationSource(imu=imu_rotations(ImuConfig(), imu))
        graph = PoseGraph(tilt_prior_sigma_rad=0.1 if preintegration else None)
        reg = FakeRegistration(blind=range(4, 15), step_m=1.0)
        odo = Odometry(
            graph, SlowCnn(), rotations, registration=reg, imu_preintegration=preintegration
        )
        for k in range(15):
            odo.step(_scan(0.1 * k))
        graph.optimize()
        steps[preintegration] = np.diff(graph.poses()[:, 0, 3])
    np.testing.assert_allclose(steps[True], 1.0, atol=0.01)
    np.testing.assert_allclose(steps[False][:3], 1.0, atol=0.01)
    np.testing.assert_allclose(steps[False][4:], 0.8, atol=0.01)
