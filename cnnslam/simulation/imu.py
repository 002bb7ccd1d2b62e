# SPDX-License-Identifier: MIT
"""A strapdown IMU on the trajectory: body rates and specific force, white noise, bias walks."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cnnslam.errors import SimulationError
from cnnslam.simulation.motion import Trajectory
from cnnslam.types import ImuSamples

GRAVITY_M_S2 = 9.80665
_DEG = np.pi / 180.0
_HOUR = 3600.0


@dataclass(frozen=True)
class ImuGrade:
    """Continuous-time noise densities of one IMU, SI units."""

    name: str
    gyro_noise_rad_s_sqrt_hz: float  # angle random walk
    gyro_bias_rw_rad_s2_sqrt_hz: float  # rate random walk driving the gyro bias
    gyro_bias_init_rad_s: float  # 1-sigma turn-on bias
    accel_noise_m_s2_sqrt_hz: float  # velocity random walk
    accel_bias_rw_m_s3_sqrt_hz: float
    accel_bias_init_m_s2: float


def _bias_rw(instability: float, tau_s: float = _HOUR) -> float:
    # A random walk that reaches the datasheet bias instability after about tau_s.
    return instability / np.sqrt(tau_s)


IMU_GRADES: dict[str, ImuGrade] = {
    # OXTS RT3003 (the KITTI INS), datasheet: gyro bias instability 2 deg/h, ARW 0.2 deg/sqrt(h);
    # accelerometer bias stability ~20 ug, noise ~0.005 m/s^2 rms at 100 Hz (5e-4 m/s^2/sqrt(Hz)).
    "oxts-rt3003": ImuGrade(
        "oxts-rt3003",
        gyro_noise_rad_s_sqrt_hz=0.2 * _DEG / np.sqrt(_HOUR),
        gyro_bias_rw_rad_s2_sqrt_hz=_bias_rw(2.0 * _DEG / _HOUR),
        gyro_bias_init_rad_s=2.0 * _DEG / _HOUR,
        accel_noise_m_s2_sqrt_hz=5e-4,
        accel_bias_rw_m_s3_sqrt_hz=_bias_rw(20e-6 * GRAVITY_M_S2),
        accel_bias_init_m_s2=20e-6 * GRAVITY_M_S2,
    ),
    # Consumer MEMS (MPU-9250 / BMI088 datasheets): gyro 0.01 deg/s/sqrt(Hz), bias instability
    # ~10 deg/h, turn-on bias ~0.5 deg/s after calibration; accel 300 ug/sqrt(Hz), ~0.04 m/s^2
    # bias instability, turn-on bias ~0.1 m/s^2.
    "mems": ImuGrade(
        "mems",
        gyro_noise_rad_s_sqrt_hz=0.01 * _DEG,
        gyro_bias_rw_rad_s2_sqrt_hz=_bias_rw(10.0 * _DEG / _HOUR, 100.0),
        gyro_bias_init_rad_s=0.5 * _DEG,
        accel_noise_m_s2_sqrt_hz=300e-6 * GRAVITY_M_S2,
        accel_bias_rw_m_s3_sqrt_hz=_bias_rw(0.04, 100.0),
        accel_bias_init_m_s2=0.1,
    ),
    "perfect": ImuGrade("perfect", 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
}


def get_imu_grade(name: str) -> ImuGrade:
    """The IMU grade of a name in IMU_GRADES."""
    try:
        return IMU_GRADES[name]
    except KeyError:
        raise SimulationError(
            f"--imu {name!r} is unknown; valid values: {', '.join(IMU_GRADES)}"
        ) from None


class ImuSimulator:
    """Samples an IMU rigidly mounted at T_lidar_imu on the LiDAR, with continuous bias states."""

    def __init__(
        self,
        grade: ImuGrade,
        rate_hz: float = 100.0,
        T_lidar_imu: np.ndarray | None = None,
        rng: np.random.Generator | None = None,
    ):
        self.grade, self.rate_hz = grade, float(rate_hz)
        self.T_li = np.eye(4) if T_lidar_imu is None else np.asarray(T_lidar_imu, float)
        self.rng = rng or np.random.default_rng(0)
        self.bg = self.rng.normal(0.0, grade.gyro_bias_init_rad_s, 3)
        self.ba = self.rng.normal(0.0, grade.accel_bias_init_m_s2, 3)

    def sample(self, traj: Trajectory, t_s: np.ndarray, stamp_ns: np.ndarray) -> ImuSamples:
        """Measurements at trajectory times t_s (M,), stamped stamp_ns (M,); advances the biases."""
        g, dt = self.grade, 1.0 / self.rate_hz
        t_s = np.asarray(t_s, float)
        R_wl, w_l, a_wl = traj.kinematics(t_s)
        R_li, p_li = self.T_li[:3, :3], self.T_li[:3, 3]
        if np.any(p_li):
            # Lever arm: the IMU point feels alpha x r + w x (w x r) on top of the LiDAR's motion.
            h = 1e-3
            alpha = (traj.kinematics(t_s + h)[1] - traj.kinematics(t_s - h)[1]) / (2 * h)
            extra = np.cross(alpha, p_li) + np.cross(w_l, np.cross(w_l, p_li))
            a_wl = a_wl + np.einsum("nij,nj->ni", R_wl, extra)
        g_world = np.array([0.0, 0.0, -GRAVITY_M_S2])
        f_l = np.einsum("nji,nj->ni", R_wl, a_wl - g_world)  # specific force, LiDAR axes
        gyro = w_l @ R_li  # R_li^T w, row-wise
        accel = f_l @ R_li
        m = len(t_s)
        sq = np.sqrt(self.rate_hz)  # discrete white noise sigma = density * sqrt(rate)
        bg = self.bg + np.cumsum(
            self.rng.normal(0, g.gyro_bias_rw_rad_s2_sqrt_hz * np.sqrt(dt), (m, 3)), 0
        )
        ba = self.ba + np.cumsum(
            self.rng.normal(0, g.accel_bias_rw_m_s3_sqrt_hz * np.sqrt(dt), (m, 3)), 0
        )
        if m:
            self.bg, self.ba = bg[-1], ba[-1]
        gyro = gyro + bg + self.rng.normal(0.0, g.gyro_noise_rad_s_sqrt_hz * sq, (m, 3))
        accel = accel + ba + self.rng.normal(0.0, g.accel_noise_m_s2_sqrt_hz * sq, (m, 3))
        return ImuSamples(stamp_ns=np.asarray(stamp_ns, np.int64), gyro=gyro, accel=accel)
