# SPDX-License-Identifier: MIT
"""Continuous-time LiDAR trajectories: a cumulative cubic B-spline on SO(3) x R^3.

Seeded car-like drives at KITTI speeds, or the real KITTI ground truth moved into the LiDAR frame.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cnnslam.errors import SimulationError, TrajectoryError
from cnnslam.geometry import inv_pose, rpy_to_matrix, so3_log
from cnnslam.io.trajectory import read_kitti_poses

# Velodyne -> left camera of KITTI odometry sequences 00-02 (calib.txt `Tr`). Later sequences
# differ by a few mrad; for a simulator that only needs a plausible LiDAR path this is enough.
KITTI_TR_00_02 = np.array([
    [4.276802385584e-04, -9.999672484946e-01, -8.084491683471e-03, -1.198459927713e-02],
    [-7.210626507497e-03, 8.081198471645e-03, -9.999413164504e-01, -5.403984729748e-02],
    [9.999738645903e-01, 4.859485810390e-04, -7.206933692422e-03, -2.921968648686e-01],
    [0.0, 0.0, 0.0, 1.0],
])  # fmt: skip
KITTI_PERIOD_S = 0.1  # the KITTI ground truth is one pose a scan at ~10 Hz

# Cumulative basis of the uniform cubic B-spline: B~(u) = C @ [1, u, u^2, u^3].
_C = np.array([[6.0, 0, 0, 0], [5, 3, -3, 1], [1, 3, 3, -2], [0, 0, 0, 1]]) / 6.0


def so3_exp_batch(w: np.ndarray) -> np.ndarray:
    """Rodrigues for many rotation vectors (N, 3) -> (N, 3, 3)."""
    theta = np.linalg.norm(w, axis=-1)
    small = theta < 1e-8
    th = np.where(small, 1.0, theta)
    a = np.where(small, 1.0 - theta**2 / 6.0, np.sin(th) / th)
    b = np.where(small, 0.5 - theta**2 / 24.0, (1.0 - np.cos(th)) / th**2)
    K = np.zeros(w.shape[:-1] + (3, 3))
    K[..., 0, 1], K[..., 0, 2], K[..., 1, 2] = -w[..., 2], w[..., 1], -w[..., 0]
    K[..., 1, 0], K[..., 2, 0], K[..., 2, 1] = w[..., 2], -w[..., 1], w[..., 0]
    eye = np.broadcast_to(np.eye(3), K.shape)
    return eye + a[..., None, None] * K + b[..., None, None] * (K @ K)


@dataclass
class _Eval:
    R: np.ndarray  # (N, 3, 3)
    p: np.ndarray  # (N, 3)
    omega_body: np.ndarray  # (N, 3) rad/s
    v_world: np.ndarray  # (N, 3) m/s
    a_world: np.ndarray  # (N, 3) m/s^2


class Trajectory:
    """Pose of the LiDAR in the world at any time, with its angular velocity and acceleration."""

    def __init__(self, control_T: np.ndarray, dt_s: float, t0_s: float = 0.0):
        control_T = np.array(control_T, dtype=np.float64)
        if len(control_T) < 2:
            raise SimulationError("--trajectory needs at least 2 poses")
        # Re-orthonormalise: KITTI poses are printed with 7 digits.
        U, _, Vt = np.linalg.svd(control_T[:, :3, :3])
        control_T[:, :3, :3] = U @ Vt
        self.dt_s, self.t0_s, self.n = float(dt_s), float(t0_s), len(control_T)
        # Two constant-velocity poses beyond each end, so sweeps around the end stamps evaluate.
        step0 = inv_pose(control_T[1]) @ control_T[0]
        step1 = inv_pose(control_T[-2]) @ control_T[-1]
        pre = [control_T[0] @ step0 @ step0, control_T[0] @ step0]
        post = [control_T[-1] @ step1, control_T[-1] @ step1 @ step1]
        self._T = np.concatenate([np.stack(pre), control_T, np.stack(post)])
        self._d = np.stack(
            [
                so3_log(a[:3, :3].T @ b[:3, :3])
                for a, b in zip(self._T[:-1], self._T[1:], strict=True)
            ]
        )
        self._dp = np.diff(self._T[:, :3, 3], axis=0)

    def mounted(self, M: np.ndarray) -> Trajectory:
        """The path of a sensor fixed at M (4, 4) in this trajectory's frame: T(t) M."""
        return Trajectory(self._T[2 : 2 + self.n] @ np.asarray(M, float), self.dt_s, self.t0_s)

    def climbing(self, rate_mps: float) -> Trajectory:
        """This path with a steady vertical velocity added, z(t) + rate t: ramps, and the vertical
        drift of a ground truth such as KITTI 08's (its first 100 poses rise 0.18 m a scan)."""
        T = self._T[2 : 2 + self.n].copy()
        T[:, 2, 3] += rate_mps * (self.t0_s + self.dt_s * np.arange(self.n))
        return Trajectory(T, self.dt_s, self.t0_s)

    def hilly(self, max_grade: float, rng: np.random.Generator) -> Trajectory:
        """This path over hills: a smooth grade g(s) of at most max_grade (rise over run) along
        the distance driven, the height its integral, the body pitched nose-up by atan(g).

        Unlike climbing(), the car follows its road as on KITTI 09 and 10, whose grades reach
        10-12 %; standing, it neither rises nor sinks.
        """
        T = self._T[2 : 2 + self.n].copy()
        ds = np.linalg.norm(np.diff(T[:, :2, 3], axis=0), axis=1)
        s = np.concatenate([[0.0], np.cumsum(ds)])
        # Three waves of 40-250 m, so a 40-scan piece holds a grade and often its change.
        lam = rng.uniform(40.0, 250.0, 3)
        amp, phase = rng.uniform(0.3, 1.0, 3), rng.uniform(0.0, 2 * np.pi, 3)
        wave = np.sin(2 * np.pi * s[:, None] / lam + phase) @ amp / np.sqrt(0.5 * amp @ amp)
        # A unit-RMS wave through a soft limit: half the hills steeper than 0.6 max_grade.
        grade = max_grade * np.tanh(rng.uniform(0.5, 1.5) * wave)
        T[:, 2, 3] += np.concatenate([[0.0], np.cumsum(0.5 * (grade[1:] + grade[:-1]) * ds)])
        heading = np.arctan2(T[:, 1, 0], T[:, 0, 0])
        left = np.stack([-np.sin(heading), np.cos(heading), np.zeros(self.n)], axis=1)
        # A positive turn about the left axis lowers the nose: nose-up is -atan(g).
        T[:, :3, :3] = so3_exp_batch(-np.arctan(grade)[:, None] * left) @ T[:, :3, :3]
        return Trajectory(T, self.dt_s, self.t0_s)

    @property
    def t_start(self) -> float:
        """First time the spline is defined (one knot before the first control pose)."""
        return self.t0_s - self.dt_s

    @property
    def t_end(self) -> float:
        """Last time the spline is defined (one knot after the last control pose)."""
        return self.t0_s + self.n * self.dt_s - 1e-9

    def _eval(self, t: np.ndarray) -> _Eval:
        t = np.atleast_1d(np.asarray(t, dtype=np.float64))
        x = np.clip((t - self.t0_s) / self.dt_s, -1.0, self.n - 1e-9)
        seg = np.floor(x).astype(np.int64)
        u = x - seg
        i = seg + 2  # index of control pose c_{i-1} in the padded array is seg + 1
        U = np.stack([np.ones_like(u), u, u**2, u**3], axis=1)
        dU = np.stack([np.zeros_like(u), np.ones_like(u), 2 * u, 3 * u**2], axis=1)
        ddU = np.stack([np.zeros_like(u), np.zeros_like(u), 2 * np.ones_like(u), 6 * u], axis=1)
        B, dB, ddB = U @ _C.T, dU @ _C.T, ddU @ _C.T
        R = self._T[i - 1, :3, :3].copy()
        p = self._T[i - 1, :3, 3].copy()
        omega = np.zeros((len(t), 3))
        v = np.zeros((len(t), 3))
        a = np.zeros((len(t), 3))
        for j in (1, 2, 3):
            d = self._d[i - 2 + j]
            A = so3_exp_batch(B[:, j, None] * d)
            R = R @ A
            omega = np.einsum("nji,nj->ni", A, omega) + dB[:, j, None] * d
            dp = self._dp[i - 2 + j]
            p += B[:, j, None] * dp
            v += dB[:, j, None] * dp
            a += ddB[:, j, None] * dp
        return _Eval(R, p, omega / self.dt_s, v / self.dt_s, a / self.dt_s**2)

    def poses(self, t: np.ndarray) -> np.ndarray:
        """Poses (N, 4, 4) of the LiDAR in the world at times t (s)."""
        e = self._eval(t)
        T = np.tile(np.eye(4), (len(e.p), 1, 1))
        T[:, :3, :3], T[:, :3, 3] = e.R, e.p
        return T

    def pose(self, t: float) -> np.ndarray:
        """Pose (4, 4) of the LiDAR in the world at time t (s)."""
        return self.poses(np.array([t]))[0]

    def kinematics(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(R (N,3,3) body->world, body angular velocity (N,3) rad/s, world accel (N,3) m/s^2)."""
        e = self._eval(t)
        return e.R, e.omega_body, e.a_world

    def velocity(self, t: np.ndarray) -> np.ndarray:
        """World-frame velocity (N, 3) m/s."""
        return self._eval(t).v_world

    def path(self, step_m: float = 1.0, mount_height_m: float = 0.0) -> np.ndarray:
        """Stations (M, 3) every step_m along the road under the sensor (positions minus mount)."""
        ts = np.arange(self.t_start, self.t_end, 0.02)
        e = self._eval(ts)
        ground = e.p - mount_height_m * e.R[:, :, 2]
        s = np.concatenate(
            [[0.0], np.cumsum(np.linalg.norm(np.diff(ground[:, :2], axis=0), axis=1))]
        )
        keep = np.concatenate([[True], np.diff(s) > 1e-6])
        s, ground = s[keep], ground[keep]
        if s[-1] < step_m:
            # Standing (nearly) still: one step along the heading, so the road has a direction.
            ahead = e.R[0, :, 0] * np.array([1.0, 1.0, 0.0])
            ahead /= max(np.linalg.norm(ahead), 1e-9)
            return np.stack([ground[0], ground[0] + step_m * ahead])
        q = np.arange(0.0, s[-1], step_m)
        return np.stack([np.interp(q, s, ground[:, k]) for k in range(3)], axis=1)


def kitti_trajectory(
    path: str | Path, max_scans: int | None = None, start_scan: int = 0
) -> Trajectory:
    """The LiDAR path of a KITTI poses file (camera frame) as a 10 Hz spline, x fwd, z up.

    start_scan skips the first poses (a piece of a long drive); time 0 is the first pose kept.
    """
    try:
        T_cam = read_kitti_poses(path)
    except TrajectoryError as e:
        raise SimulationError(f"--trajectory: {e}") from None
    if start_scan >= len(T_cam) - 1:
        raise SimulationError(
            f"--trajectory: {path} has {len(T_cam)} poses, start_scan {start_scan} leaves < 2"
        )
    T_cam = T_cam[start_scan:]
    if max_scans is not None:
        T_cam = T_cam[:max_scans]
    Tr = KITTI_TR_00_02
    T_lidar = inv_pose(Tr) @ T_cam @ Tr
    return Trajectory(T_lidar, KITTI_PERIOD_S)


def _smooth_profile(
    rng: np.random.Generator,
    n: int,
    dt: float,
    pieces,
    jerk_max: float,
    acc_max: float,
    lo: float,
    hi: float,
    start_on_target: bool = False,
) -> np.ndarray:
    """Jerk-limited tracking of piecewise-constant targets (seconds, value) -> values (n,),
    from 0 or (start_on_target) from the first target."""
    targets = np.empty(n)
    k = 0
    while k < n:
        dur, val = pieces(rng)
        m = max(1, int(dur / dt))
        targets[k : k + m] = val
        k += m
    v, a = (float(targets[0]) if start_on_target else 0.0), 0.0
    out = np.empty(n)
    for k in range(n):
        # Critically damped approach: desired acceleration from the gap, clipped, jerk-limited.
        a_des = np.clip(0.8 * (targets[k] - v) - 1.2 * a, -acc_max, acc_max)
        a += np.clip(a_des - a, -jerk_max * dt, jerk_max * dt)
        v = np.clip(v + a * dt, lo, hi)
        out[k] = v
    return out


DRIVE_STYLES = ("drive", "turns", "fast", "straight")


def car_trajectory(
    seconds: float,
    seed: int = 0,
    mount_height_m: float = 1.73,
    max_speed_mps: float = 25.0,
    style: str = "drive",
) -> Trajectory:
    """A seeded drive: starts at rest, cruises 0-25 m/s, turns, stops; hills of a few percent.

    style "turns": junction manoeuvres instead, 1.5-6 m/s on curves of 5-15 m radius (up to
    ~4 deg a sweep at 10 Hz). The cruising drive keeps radii >= 20 m, so slow sharp turns
    otherwise come only from the few junctions of the KITTI pieces, too few places to learn
    them from rather than remember.

    style "fast": main-road driving at 13-24 m/s (1.3-2.4 m a sweep), already moving and never
    stopping, speeding up and slowing down between targets. The cruising drive and the KITTI
    pieces hold few sweeps above 1.8 m, and the CNN-t read the demo's 16-19 m/s steps short.

    style "straight": the cruising drive's speeds on a straight, level road (a tunnel).
    """
    if not seconds > 0:
        raise SimulationError(f"--seconds must be > 0, got {seconds}")
    if style not in DRIVE_STYLES:
        raise SimulationError(f"drive style must be one of {DRIVE_STYLES}, got {style!r}")
    turns, fast, straight = style == "turns", style == "fast", style == "straight"
    rng = np.random.default_rng(seed)
    dt = 0.01
    n = int(np.ceil((seconds + 1.0) / dt)) + 1

    def speed_piece(r):
        if fast:
            return r.uniform(3.0, 8.0), r.uniform(13.0, min(24.0, max_speed_mps))
        if r.random() < 0.12:
            return r.uniform(2.0, 6.0), 0.0  # a stop: traffic light
        if turns:
            return r.uniform(2.0, 6.0), r.uniform(1.5, 6.0)
        return r.uniform(5.0, 15.0), r.uniform(6.0, max_speed_mps)

    # Stand still the first second: IMU at rest, a static first scan. Junction manoeuvres and
    # main-road stretches are short pieces of a drive: they start moving.
    moving = turns or fast
    rest = 0 if moving else int(1.0 / dt)
    speed = np.zeros(n)
    speed[rest:] = _smooth_profile(
        rng, n - rest, dt, speed_piece, 1.5, 2.5, 0.0, max_speed_mps, start_on_target=moving
    )

    def curv_piece(r):
        if turns:
            if r.random() < 0.2:
                return r.uniform(1.0, 3.0), 0.0
            return r.uniform(2.0, 5.0), r.choice([-1.0, 1.0]) / r.uniform(5.0, 15.0)
        if r.random() < 0.6:
            return r.uniform(3.0, 10.0), 0.0
        radius = r.uniform(20.0, 250.0)
        return r.uniform(2.0, 6.0), r.choice([-1.0, 1.0]) / radius

    # Curvature follows its own smooth profile (clothoid-like transitions); lateral accel <= 3.
    # (jerk, rate, bound) of the curvature: junctions bend into 5 m radii within a second.
    jerk, rate, k_max = (0.5, 0.3, 0.2) if turns else (0.02, 0.05, 0.05)
    kappa_raw = _smooth_profile(
        rng, n, dt, curv_piece, jerk, rate, -k_max, k_max, start_on_target=turns
    )
    kappa = np.clip(
        kappa_raw, -3.0 / np.maximum(speed, 1.0) ** 2, 3.0 / np.maximum(speed, 1.0) ** 2
    )
    if straight:
        kappa = np.zeros(n)
    s = np.cumsum(speed) * dt
    yaw = np.cumsum(speed * kappa) * dt
    x, y = np.cumsum(speed * np.cos(yaw)) * dt, np.cumsum(speed * np.sin(yaw)) * dt
    # Gentle hills along the road: slopes up to ~4 %.
    lam = rng.uniform(150.0, 600.0, 3)
    amp = rng.uniform(0.3, 1.0, 3) * 0.04 * lam / (2 * np.pi) / 3 * (not straight)
    ph = rng.uniform(0, 2 * np.pi, 3)
    z = (amp[None] * np.sin(2 * np.pi * s[:, None] / lam[None] + ph[None])).sum(1)
    dz = (amp[None] * 2 * np.pi / lam[None] * np.cos(2 * np.pi * s[:, None] / lam[None] + ph)).sum(
        1
    )
    pitch = -np.arctan(dz)
    # Body roll leans out of turns (~0.5 deg per m/s^2), plus a small road camber wobble.
    roll = -np.deg2rad(0.5) * speed**2 * kappa + np.deg2rad(0.3) * np.sin(s / 37.0 + ph[0])
    step = 5  # control poses every 50 ms
    idx = np.arange(0, n, step)
    T = np.tile(np.eye(4), (len(idx), 1, 1))
    for k, i in enumerate(idx):
        R = rpy_to_matrix(roll[i], pitch[i], yaw[i])
        T[k, :3, :3] = R
        T[k, :3, 3] = np.array([x[i], y[i], z[i]]) + mount_height_m * R[:, 2]
    return Trajectory(T, dt * step, t0_s=0.0)
