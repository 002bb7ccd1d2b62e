# SPDX-License-Identifier: MIT
"""Three- and five-pose graphs with known answers."""

import numpy as np
import pytest

from cnnslam.geometry import make_pose, relative, rpy_to_matrix
from cnnslam.graph import PoseGraph

SIGMA_T_M = 0.01
SIGMA_R_RAD = 1e-3


def _truth(n: int = 3) -> list[np.ndarray]:
    Ts = [np.eye(4)]
    for k in range(1, n):
        step = make_pose(rpy_to_matrix(0.02 * k, -0.01, 0.1), np.array([1.0, 0.2 * k, 0.05]))
        Ts.append(Ts[-1] @ step)
    return Ts


def _graph(Ts, mode="batch", kernel="huber", outlier=None, skip=False, guess_noise=0.0):
    rng = np.random.default_rng(1)
    g = PoseGraph(mode=mode, robust_kernel=kernel)
    cov_t, cov_r = np.eye(3) * SIGMA_T_M**2, np.eye(3) * SIGMA_R_RAD**2
    for i, T in enumerate(Ts):
        guess = (
            T
            if i == 0
            else T
            @ make_pose(
                rpy_to_matrix(*rng.normal(0, guess_noise, 3)), rng.normal(0, 5 * guess_noise, 3)
            )
        )
        g.add_pose(i, guess)
        pairs = [(i - 1, i)] + ([(i - 2, i)] if skip and i >= 2 else [])
        for a, b in pairs if i else []:
            rel = relative(Ts[a], Ts[b])
            t = rel[:3, 3] + (outlier if (a, b) == (0, 1) and outlier is not None else 0.0)
            g.add_translation(a, b, t, cov_t)
            g.add_rotation(a, b, rel[:3, :3], cov_r)
        if mode == "incremental":
            g.update()
    return g


def _opt(g):
    g.optimize()
    return g.poses()


def _err(P, Ts):
    return max(np.abs(P[k] - Ts[k]).max() for k in range(len(Ts)))


def test_exact_measurements_give_exact_trajectory():
    Ts = _truth(3)
    g = _graph(Ts)
    info = g.optimize()
    assert info["final_error"] < 1e-10
    assert _err(g.poses(), Ts) < 1e-6


def test_translation_and_rotation_factors_determine_poses_from_bad_guesses():
    Ts = _truth(3)
    g = _graph(Ts, guess_noise=0.1)
    assert _err(g.poses(), Ts) > 0.1
    g.optimize()
    assert _err(g.poses(), Ts) < 1e-6


def test_outlier_translation_is_downweighted_by_huber():
    Ts = _truth(5)
    outlier = np.array([5.0, 0.0, 0.0])
    err = {
        k: _err(_opt(_graph(Ts, kernel=k, outlier=outlier, skip=True)), Ts)
        for k in ("none", "huber", "cauchy")
    }
    assert err["none"] > 0.5  # least squares spreads the 5 m blunder over the trajectory
    assert err["huber"] < 0.25 * err["none"]
    assert err["cauchy"] < 0.05


def test_incremental_matches_batch():
    Ts = _truth(5)
    batch = _graph(Ts, guess_noise=0.05, skip=True, outlier=np.array([0.05, 0, 0]))
    batch.optimize()
    inc = _graph(
        Ts, mode="incremental", guess_noise=0.05, skip=True, outlier=np.array([0.05, 0, 0])
    )
    preview = inc.poses()  # iSAM2's online estimate, within its relinearisation threshold
    assert np.abs(preview - batch.poses()).max() < 0.02
    inc.optimize()
    assert np.abs(inc.poses() - batch.poses()).max() < 1e-6


def test_gravity_factor_fixes_roll_and_pitch():
    tilt = rpy_to_matrix(0.1, -0.05, 0.3)
    g = PoseGraph(prior_sigma_rad=1.0)  # a loose prior: gravity must pull roll and pitch
    g.add_pose(0, np.eye(4))
    g.add_gravity(0, tilt.T @ np.array([0.0, 0.0, -1.0]), sigma_rad=1e-3)
    g.optimize()
    R = g.poses()[0][:3, :3]
    down = np.array([0.0, 0.0, -1.0])
    np.testing.assert_allclose(R @ (tilt.T @ down), down, atol=1e-6)


def test_marginals_shape_and_bad_arguments():
    g = _graph(_truth(3))
    g.optimize()
    assert g.marginal_covariances().shape == (3, 6, 6)
    with pytest.raises(ValueError):
        PoseGraph(robust_kernel="tukey")
    with pytest.raises(ValueError):
        g.add_translation(0, 7, np.zeros(3), np.eye(3))


def test_full_imu_factor_with_translations():
    import gtsam

    from cnnslam.imu import preintegrate, preintegration_params
    from cnnslam.types import ImuSamples

    # Constant velocity 2 m/s along x, level: the accelerometer reads +g up.
    stamps = np.arange(0, 301) * 1_000_000  # 1 kHz for 0.3 s
    imu = ImuSamples(stamps, np.zeros((301, 3)), np.tile([0.0, 0.0, 9.80665], (301, 1)))
    params = preintegration_params()
    g = PoseGraph()
    for i in range(4):
        g.add_pose(i, make_pose(t=np.array([0.2 * i + 0.03, 0.0, 0.0])) if i else np.eye(4))
    for i in range(3):
        pim = preintegrate(imu, i * 100_000_000, (i + 1) * 100_000_000, params)
        assert isinstance(pim, gtsam.PreintegratedImuMeasurements)
        g.add_imu_preintegrated(i, i + 1, pim)
        g.add_translation(i, i + 1, np.array([0.2, 0.0, 0.0]), np.eye(3) * SIGMA_T_M**2)
    g.optimize()
    np.testing.assert_allclose(g.poses()[:, :3, 3], [[0.2 * i, 0, 0] for i in range(4)], atol=1e-4)


def _turn_on_a_slope(slope_rad: float, tilt_prior_sigma_rad: float | None) -> float:
    """Largest position error of a graph of exact registrations and ImuFactors along a 10 s,
    10 m/s turn on a road pitched slope_rad against gravity, when the graph is handed the level
    gravity (0, 0, -1), as the first sweep of an accelerating start reads it."""
    from cnnslam.geometry import rot_y, rot_z
    from cnnslam.imu import GRAVITY_M_S2, preintegrate, preintegration_params
    from cnnslam.types import ImuSamples

    w, v, n = 0.3, 10.0, 100  # rad/s, m/s, 0.1 s steps
    t = np.arange(0, 10 * n + 1) * 0.01  # 100 Hz
    g_true = rot_y(slope_rad).T @ np.array([0.0, 0.0, -1.0])
    f = [np.array([0.0, w * v, 0.0]) - rot_z(w * s).T @ (GRAVITY_M_S2 * g_true) for s in t]
    imu = ImuSamples((t * 1e9).round().astype(np.int64), np.tile([0, 0, w], (len(t), 1)), f)
    Ts = [
        make_pose(rot_z(w * s), v / w * np.array([np.sin(w * s), 1 - np.cos(w * s), 0.0]))
        for s in 0.1 * np.arange(n + 1)
    ]
    g = PoseGraph(tilt_prior_sigma_rad=tilt_prior_sigma_rad)
    params = preintegration_params()
    info = np.diag([1e-3**-2] * 3 + [1e-2**-2] * 3)
    for k, T in enumerate(Ts):
        g.add_pose(k, T)
        if k:
            g.add_relative(k - 1, k, relative(Ts[k - 1], T), info)
            g.add_imu_preintegrated(k - 1, k, preintegrate(imu, (k - 1) * 10**8, k * 10**8, params))
    g.optimize()
    return max(np.linalg.norm(P[:3, 3] - T[:3, 3]) for P, T in zip(g.poses(), Ts, strict=True))


def test_the_imu_finds_gravity_the_first_sweep_misread():
    slope = np.radians(0.5)  # an accelerating start at 0.09 m/s^2 tilts the first reading so
    assert _turn_on_a_slope(slope, None) > 0.3  # held: the velocities bend the path, m
    assert _turn_on_a_slope(slope, 0.1) < 0.02  # left to the IMU: found
    assert _turn_on_a_slope(0.0, 0.1) < 0.02
