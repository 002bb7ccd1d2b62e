# SPDX-License-Identifier: MIT
"""Gyro integration, bias, gravity and gaps on synthetic IMU streams with known answers."""

import numpy as np

from cnnslam.geometry import rot_z, rotation_angle, rpy_to_matrix, so3_exp
from cnnslam.imu import estimate_gyro_bias, find_gaps, gravity_direction, integrate_rotation
from cnnslam.types import ImuSamples

G = 9.80665
RATE_HZ = 200


def _imu(seconds=2.0, gyro=(0.0, 0.0, 0.0), accel=(0.0, 0.0, G), noise=0.0, seed=0):
    n = int(seconds * RATE_HZ) + 1
    rng = np.random.default_rng(seed)
    stamps = (np.arange(n) * 1e9 / RATE_HZ).astype(np.int64)
    g = np.tile(gyro, (n, 1)) + rng.normal(0, noise, (n, 3))
    a = np.tile(accel, (n, 1)) + rng.normal(0, 10 * noise, (n, 3))
    return ImuSamples(stamps, g, a)


def test_constant_rate_gives_exact_rotation_between_off_grid_stamps():
    w = np.array([0.1, -0.2, 0.5])
    imu = _imu(gyro=w)
    t0, t1 = 123_456_789, 223_456_789  # between samples: the ends are interpolated
    R, cov = integrate_rotation(imu, t0, t1)
    np.testing.assert_allclose(R, so3_exp(w * 0.1), atol=1e-12)
    assert np.all(np.linalg.eigvalsh(cov) > 0)


def test_covariance_scales_with_interval():
    imu = _imu(gyro=(0.0, 0.0, 0.3))
    sigma = 1e-3
    _, c1 = integrate_rotation(imu, 0, 100_000_000, gyro_noise_rad_s_sqrt_hz=sigma)
    _, c2 = integrate_rotation(imu, 0, 200_000_000, gyro_noise_rad_s_sqrt_hz=sigma)
    np.testing.assert_allclose(np.trace(c1), 3 * sigma**2 * 0.1, rtol=1e-3)
    np.testing.assert_allclose(np.trace(c2) / np.trace(c1), 2.0, rtol=1e-3)


def test_bias_extrinsic_and_time_offset():
    bias = np.array([0.01, -0.02, 0.005])
    imu = _imu(gyro=bias + np.array([0.0, 0.0, 1.0]))
    R_LI = rpy_to_matrix(np.pi, 0.0, 0.0)  # IMU mounted upside down
    R, _ = integrate_rotation(imu, 0, 100_000_000, bias=bias, extrinsic_R=R_LI, time_offset_s=0.5)
    np.testing.assert_allclose(R, rot_z(-0.1), atol=1e-12)


def test_bias_from_static_start_and_none_when_moving():
    bias = np.array([0.002, -0.001, 0.003])
    est = estimate_gyro_bias(_imu(gyro=bias, noise=1e-3), window_s=1.0)
    np.testing.assert_allclose(est, bias, atol=3e-4)
    moving = _imu(gyro=bias)
    moving.gyro[:, 2] += np.sin(np.arange(len(moving)) * 0.1)
    assert estimate_gyro_bias(moving) is None


def test_gravity_direction_level_tilted_and_accelerating():
    np.testing.assert_allclose(gravity_direction(_imu(), 500_000_000), [0, 0, -1], atol=1e-12)
    tilt = rpy_to_matrix(0.2, -0.1, 0.0)
    g = gravity_direction(_imu(accel=tilt.T @ np.array([0, 0, G])), 500_000_000)
    np.testing.assert_allclose(tilt @ g, [0, 0, -1], atol=1e-12)
    assert gravity_direction(_imu(accel=(3.0, 0.0, G)), 500_000_000) is None
    assert rotation_angle(np.eye(3)) == 0.0


def test_gaps_detected():
    imu = _imu()
    assert not find_gaps(imu, 100_000_000, 200_000_000, max_gap_s=0.05)
    keep = (imu.stamp_ns < 120_000_000) | (imu.stamp_ns > 190_000_000)
    holed = ImuSamples(imu.stamp_ns[keep], imu.gyro[keep], imu.accel[keep])
    assert find_gaps(holed, 100_000_000, 200_000_000, max_gap_s=0.05)
    assert find_gaps(imu, 1_900_000_000, 2_100_000_000, max_gap_s=0.05)  # past the end


def test_still_holds_at_rest_and_ends_at_the_first_push():
    """At rest for 2 s (a gyro bias read there), then 0.5 m/s^2 forward: still() is true for
    every step before the push and false for the step the push falls in and after."""
    from cnnslam.config import ImuConfig
    from cnnslam.imu import imu_rotations

    imu = _imu(seconds=4.0, gyro=(0.001, -0.002, 0.0015), noise=1e-4)
    imu.accel[imu.stamp_ns >= int(2.05e9), 0] += 0.5
    rot = imu_rotations(ImuConfig(), imu)
    assert rot.bias is not None
    steps = [(int(t * 1e9), int((t + 0.1) * 1e9)) for t in np.arange(0.0, 3.0, 0.1)]
    still = [rot.still(t0, t1) for t0, t1 in steps]
    assert all(still[:20]) and not any(still[20:])
    # A turn in place is no rest either.
    imu = _imu(seconds=4.0)
    imu.gyro[imu.stamp_ns >= int(2.05e9), 2] += 0.05
    rot = imu_rotations(ImuConfig(), imu)
    assert rot.still(int(1.0e9), int(1.1e9)) and not rot.still(int(2.0e9), int(2.1e9))
