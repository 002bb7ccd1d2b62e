# SPDX-License-Identifier: MIT
"""Gyro and accelerometer between scan stamps: relative rotations, gravity, bias, gaps."""

from __future__ import annotations

import gtsam
import numpy as np

from cnnslam.errors import CnnSlamError
from cnnslam.geometry import make_pose, rpy_to_matrix, skew, so3_exp
from cnnslam.types import ImuSamples

GRAVITY_M_S2 = 9.80665
STATIC_GYRO_STD_RAD_S = 0.02  # above this spread of the gyro the platform is not still
STATIC_ACCEL_STD_M_S2 = 0.2
STATIC_MAX_RATE_RAD_S = 0.02  # ~1.1 deg/s: above any MEMS gyro bias, below a turn
STATIC_MAX_ACCEL_DEV_M_S2 = 0.1  # |mean specific force| - g when still
STILL_ACCEL_DEV_M_S2 = 0.05  # a step whose mean specific force moved this far from rest moved
STILL_RATE_DEV_RAD_S = 0.005  # ... or whose rate left the gyro bias by this much
GYRO_NOISE_RAD_S_SQRT_HZ = 1.7e-4
NS = 1e-9


class ImuCoverageError(CnnSlamError):
    """The IMU stream does not cover the requested interval."""


def _right_jacobian(phi: np.ndarray) -> np.ndarray:
    """Right Jacobian of SO(3) at rotation vector phi."""
    theta = float(np.linalg.norm(phi))
    K = skew(phi)
    if theta < 1e-6:
        return np.eye(3) - 0.5 * K
    return (
        np.eye(3) - (1 - np.cos(theta)) / theta**2 * K + (theta - np.sin(theta)) / theta**3 * K @ K
    )


def _samples_between(
    stamp_ns: np.ndarray, data: np.ndarray, t0_ns: int, t1_ns: int
) -> tuple[np.ndarray, np.ndarray]:
    """Times (s from t0) and values on [t0, t1], the ends interpolated linearly."""
    if len(stamp_ns) < 2 or t0_ns < stamp_ns[0] or t1_ns > stamp_ns[-1]:
        raise ImuCoverageError(
            f"IMU covers [{stamp_ns[0] if len(stamp_ns) else 'none'}, "
            f"{stamp_ns[-1] if len(stamp_ns) else 'none'}] ns, asked for [{t0_ns}, {t1_ns}]"
        )
    # The samples that bracket [t0, t1] give the same interpolation as all of them, in
    # O(log M) instead of O(M) a call (45k samples on a 4541-scan log)
    lo = max(int(np.searchsorted(stamp_ns, t0_ns, "right")) - 1, 0)
    hi = int(np.searchsorted(stamp_ns, t1_ns, "left")) + 1
    stamp_ns, data = stamp_ns[lo:hi], data[lo:hi]
    inside = (stamp_ns > t0_ns) & (stamp_ns < t1_ns)
    t = np.concatenate([[t0_ns], stamp_ns[inside], [t1_ns]]).astype(np.int64)
    ts = (t - t0_ns) * NS
    ref = (stamp_ns - t0_ns) * NS
    values = np.stack([np.interp(ts, ref, data[:, k]) for k in range(data.shape[1])], axis=1)
    return ts, values


def estimate_gyro_bias(
    imu: ImuSamples,
    window_s: float = 1.0,
    gyro_std_max_rad_s: float = STATIC_GYRO_STD_RAD_S,
    accel_std_max_m_s2: float = STATIC_ACCEL_STD_M_S2,
    gravity_m_s2: float = GRAVITY_M_S2,
) -> np.ndarray | None:
    """Mean gyro over the leading window when the platform is still there, else None."""
    if len(imu) < 2:
        return None
    sel = imu.stamp_ns <= imu.stamp_ns[0] + int(window_s / NS)
    if sel.sum() < 10 or imu.stamp_ns[sel][-1] - imu.stamp_ns[0] < 0.5 * window_s / NS:
        return None
    gyro, accel = imu.gyro[sel], imu.accel[sel]
    if gyro.std(axis=0).max() > gyro_std_max_rad_s or accel.std(axis=0).max() > accel_std_max_m_s2:
        return None
    # A steady turn at constant speed is as quiet as standing still: still also means no
    # rotation beyond what a gyro bias can be, and specific force equal to gravity.
    if np.linalg.norm(gyro.mean(axis=0)) > STATIC_MAX_RATE_RAD_S:
        return None
    if abs(np.linalg.norm(accel.mean(axis=0)) - gravity_m_s2) > STATIC_MAX_ACCEL_DEV_M_S2:
        return None
    return gyro.mean(axis=0)


def integrate_rotation(
    imu: ImuSamples,
    t0_ns: int,
    t1_ns: int,
    bias: np.ndarray | None = None,
    gyro_noise_rad_s_sqrt_hz: float = GYRO_NOISE_RAD_S_SQRT_HZ,
    extrinsic_R: np.ndarray | None = None,
    time_offset_s: float = 0.0,
) -> tuple[np.ndarray, np.ndarray]:
    """Rotation of the LiDAR at t1 in its frame at t0 and its covariance (rad^2, right-perturbed).

    extrinsic_R rotates IMU vectors into the LiDAR frame; t_imu = t_lidar + time_offset_s.
    """
    off = int(round(time_offset_s / NS))
    ts, gyro = _samples_between(imu.stamp_ns, imu.gyro, t0_ns + off, t1_ns + off)
    if bias is not None:
        gyro = gyro - bias
    R = np.eye(3)
    cov = np.zeros((3, 3))
    sigma2 = gyro_noise_rad_s_sqrt_hz**2
    for k in range(len(ts) - 1):
        dt = ts[k + 1] - ts[k]
        if dt <= 0:
            continue
        # Midpoint rate: exact for rates that vary linearly between samples.
        phi = 0.5 * (gyro[k] + gyro[k + 1]) * dt
        dR = so3_exp(phi)
        Jr = _right_jacobian(phi)
        # Forster et al. preintegration: noise of density sigma adds sigma^2 dt per step,
        # the earlier error is carried into the new frame by dR^T.
        cov = dR.T @ cov @ dR + sigma2 * dt * Jr @ Jr.T
        R = R @ dR
    if extrinsic_R is not None:
        R_LI = np.asarray(extrinsic_R, dtype=np.float64)
        R = R_LI @ R @ R_LI.T
        cov = R_LI @ cov @ R_LI.T
    return R, cov


def gravity_direction(
    imu: ImuSamples,
    t_ns: int,
    window_s: float = 0.05,
    tolerance_m_s2: float = 0.3,
    gravity_m_s2: float = GRAVITY_M_S2,
    extrinsic_R: np.ndarray | None = None,
    time_offset_s: float = 0.0,
    velocity_m_s: np.ndarray | None = None,
) -> np.ndarray | None:
    """Unit direction of gravity (down) in the LiDAR frame at t, or None while accelerating.

    velocity_m_s (LiDAR frame), when known, removes the centripetal term w x v of a turn, which
    tilts the measured direction without changing its length.
    """
    t = t_ns + int(round(time_offset_s / NS))
    half = int(0.5 * window_s / NS)
    sel = (imu.stamp_ns >= t - half) & (imu.stamp_ns <= t + half)
    if not sel.any():
        return None
    # The accelerometer measures specific force: at rest it points up, against gravity.
    a = imu.accel[sel].mean(axis=0)
    if velocity_m_s is not None:
        v = np.asarray(velocity_m_s, dtype=np.float64)
        if extrinsic_R is not None:
            v = np.asarray(extrinsic_R, dtype=np.float64).T @ v
        a = a - np.cross(imu.gyro[sel].mean(axis=0), v)
    norm = float(np.linalg.norm(a))
    if abs(norm - gravity_m_s2) > tolerance_m_s2:
        return None
    g = -a / norm
    if extrinsic_R is not None:
        g = np.asarray(extrinsic_R, dtype=np.float64) @ g
    return g


def find_gaps(imu: ImuSamples, t0_ns: int, t1_ns: int, max_gap_s: float = 0.05) -> bool:
    """True when [t0, t1] has a hole longer than max_gap_s, the ends of the stream included."""
    if len(imu) == 0:
        return True
    s = imu.stamp_ns  # sorted
    lo, hi = np.searchsorted(s, t0_ns, "left"), np.searchsorted(s, t1_ns, "right")
    # The samples just outside the interval count: they bracket its ends for interpolation.
    edges = np.asarray(s[max(lo - 1, 0) : hi + 1], dtype=np.int64)
    if len(edges) < 2 or edges[0] > t0_ns or edges[-1] < t1_ns:
        return True
    return bool(np.diff(edges).max() * NS > max_gap_s)


def preintegration_params(
    gravity_m_s2: float = GRAVITY_M_S2,
    gyro_noise_rad_s_sqrt_hz: float = GYRO_NOISE_RAD_S_SQRT_HZ,
    accel_noise_m_s2_sqrt_hz: float = 2.0e-3,
    T_lidar_imu: np.ndarray | None = None,
    gravity_dir_world: np.ndarray = (0.0, 0.0, -1.0),
) -> gtsam.PreintegrationParams:
    """gtsam preintegration settings; the body is the LiDAR, the sensor the IMU."""
    params = gtsam.PreintegrationParams(
        gravity_m_s2 * np.asarray(gravity_dir_world, dtype=np.float64)
    )
    params.setGyroscopeCovariance(np.eye(3) * gyro_noise_rad_s_sqrt_hz**2)
    params.setAccelerometerCovariance(np.eye(3) * accel_noise_m_s2_sqrt_hz**2)
    params.setIntegrationCovariance(np.eye(3) * 1e-8)  # Euler integration error, m^2/s^2
    if T_lidar_imu is not None:
        params.setBodyPSensor(gtsam.Pose3(np.asarray(T_lidar_imu, dtype=np.float64)))
    return params


def preintegrate(
    imu: ImuSamples,
    t0_ns: int,
    t1_ns: int,
    params: gtsam.PreintegrationParams,
    bias: np.ndarray | None = None,
    time_offset_s: float = 0.0,
) -> gtsam.PreintegratedImuMeasurements:
    """Accel and gyro between two scan stamps, preintegrated for an ImuFactor (full-IMU mode).

    bias (6,) is accel m/s^2 then gyro rad/s, the linearisation point of the preintegration.
    """
    off = int(round(time_offset_s / NS))
    data = np.hstack([imu.accel, imu.gyro])
    ts, values = _samples_between(imu.stamp_ns, data, t0_ns + off, t1_ns + off)
    b = np.zeros(6) if bias is None else np.asarray(bias, dtype=np.float64)
    pim = gtsam.PreintegratedImuMeasurements(params, gtsam.imuBias.ConstantBias(b[:3], b[3:]))
    for k in range(len(ts) - 1):
        dt = ts[k + 1] - ts[k]
        if dt > 0:
            mid = 0.5 * (values[k] + values[k + 1])
            pim.integrateMeasurement(mid[:3], mid[3:], dt)
    return pim


class ImuRotations:
    """Relative rotations and gravity directions from one log's IMU stream, in the LiDAR frame."""

    def __init__(
        self,
        imu: ImuSamples,
        extrinsic_rpy_deg=(0.0, 0.0, 0.0),
        extrinsic_xyz_m=(0.0, 0.0, 0.0),
        time_offset_s: float = 0.0,
        gyro_noise_rad_s_sqrt_hz: float = GYRO_NOISE_RAD_S_SQRT_HZ,
        accel_noise_m_s2_sqrt_hz: float = 2.0e-3,
        static_init_s: float = 1.0,
        gravity_m_s2: float = GRAVITY_M_S2,
        max_gap_s: float = 0.05,
        gravity_accel_tolerance_m_s2: float = 0.3,
        rotation_sigma_floor_rad: float = 0.0,
    ) -> None:
        self.imu = imu
        self.R_lidar_imu = rpy_to_matrix(*np.radians(extrinsic_rpy_deg))
        self.T_lidar_imu = make_pose(self.R_lidar_imu, np.asarray(extrinsic_xyz_m, dtype=float))
        self.time_offset_s = time_offset_s
        self.gyro_noise = gyro_noise_rad_s_sqrt_hz
        self.accel_noise = accel_noise_m_s2_sqrt_hz
        self.gravity_m_s2 = gravity_m_s2
        self.max_gap_s = max_gap_s
        self.tolerance_m_s2 = gravity_accel_tolerance_m_s2
        self.sigma_floor_rad = rotation_sigma_floor_rad
        self.bias = estimate_gyro_bias(imu, window_s=static_init_s, gravity_m_s2=gravity_m_s2)
        self.g_world = np.array([0.0, 0.0, -1.0])  # gravity in the first scan's frame, once seen
        self.static_init_s = static_init_s
        self._rest: np.ndarray | None = None  # mean specific force over the static start
        self._params = None

    def between(self, t0_ns: int, t1_ns: int) -> tuple[np.ndarray, np.ndarray] | None:
        """(R, cov) of the LiDAR at t1 in its frame at t0, or None when the IMU has a gap there."""
        off = int(round(self.time_offset_s / NS))
        if find_gaps(self.imu, t0_ns + off, t1_ns + off, self.max_gap_s):
            return None
        R, cov = integrate_rotation(
            self.imu,
            t0_ns,
            t1_ns,
            bias=self.bias,
            gyro_noise_rad_s_sqrt_hz=self.gyro_noise,
            extrinsic_R=self.R_lidar_imu,
            time_offset_s=self.time_offset_s,
        )
        w, V = np.linalg.eigh(0.5 * (cov + cov.T))
        return R, (V * np.maximum(w, self.sigma_floor_rad**2)) @ V.T  # sigma floored

    def still(self, t0_ns: int, t1_ns: int) -> bool:
        """The platform, at rest over the static start (a gyro bias was read there), felt no
        acceleration and no turn between t0 and t1: a car cannot leave rest without either."""
        if self.bias is None:
            return False
        if self._rest is None:
            sel = self.imu.stamp_ns <= self.imu.stamp_ns[0] + int(self.static_init_s / NS)
            self._rest = self.imu.accel[sel].mean(axis=0)
        off = int(round(self.time_offset_s / NS))
        sel = (self.imu.stamp_ns >= t0_ns + off) & (self.imu.stamp_ns <= t1_ns + off)
        if not sel.any():
            return False
        accel = self.imu.accel[sel].mean(axis=0) - self._rest
        rate = np.linalg.norm(self.imu.gyro[sel].mean(axis=0) - self.bias)
        return bool(np.linalg.norm(accel) < STILL_ACCEL_DEV_M_S2 and rate < STILL_RATE_DEV_RAD_S)

    def gravity(self, t_ns: int, velocity_m_s: np.ndarray | None = None) -> np.ndarray | None:
        """Unit gravity direction in the LiDAR frame at t, or None while accelerating."""
        return gravity_direction(
            self.imu,
            t_ns,
            tolerance_m_s2=self.tolerance_m_s2,
            gravity_m_s2=self.gravity_m_s2,
            extrinsic_R=self.R_lidar_imu,
            time_offset_s=self.time_offset_s,
            velocity_m_s=velocity_m_s,
        )

    def preintegrated(self, t0_ns: int, t1_ns: int) -> gtsam.PreintegratedImuMeasurements:
        """Full-IMU mode: the preintegrated measurement between two scans."""
        if self._params is None:
            self._params = preintegration_params(
                gravity_m_s2=self.gravity_m_s2,
                gyro_noise_rad_s_sqrt_hz=self.gyro_noise,
                accel_noise_m_s2_sqrt_hz=self.accel_noise,
                T_lidar_imu=self.T_lidar_imu,
                gravity_dir_world=self.g_world,
            )
        bias = None if self.bias is None else np.concatenate([np.zeros(3), self.bias])
        return preintegrate(
            self.imu, t0_ns, t1_ns, self._params, bias=bias, time_offset_s=self.time_offset_s
        )


def imu_rotations(cfg, imu: ImuSamples | None, rotation_sigma_floor_rad: float = 0.0):
    """The ImuRotations of an ImuConfig, or None for a log without (enough) IMU."""
    if imu is None or len(imu) < 2:
        return None
    return ImuRotations(
        imu,
        extrinsic_rpy_deg=cfg.extrinsic_rpy_deg,
        extrinsic_xyz_m=cfg.extrinsic_xyz_m,
        time_offset_s=cfg.time_offset_s,
        gyro_noise_rad_s_sqrt_hz=cfg.gyro_noise_rad_s_sqrt_hz,
        accel_noise_m_s2_sqrt_hz=cfg.accel_noise_m_s2_sqrt_hz,
        static_init_s=cfg.static_init_s,
        gravity_m_s2=cfg.gravity_m_s2,
        max_gap_s=cfg.max_gap_s,
        gravity_accel_tolerance_m_s2=cfg.gravity_accel_tolerance_m_s2,
        rotation_sigma_floor_rad=rotation_sigma_floor_rad,
    )
