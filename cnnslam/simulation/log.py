# SPDX-License-Identifier: MIT
"""simulate_log: a seeded drive through a procedural world, as an MCAP log plus ground truth."""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import numpy as np

from cnnslam.errors import SimulationError
from cnnslam.geometry import inv_pose, make_pose, rot_x, rot_y, step_motions
from cnnslam.io.mcap import McapWriter
from cnnslam.io.trajectory import write_kitti_poses
from cnnslam.lidar.sensors import get_sensor
from cnnslam.simulation.imu import ImuSimulator, get_imu_grade
from cnnslam.simulation.lidar import LidarSimulator
from cnnslam.simulation.motion import car_trajectory, kitti_trajectory
from cnnslam.simulation.world import Traffic, World, check_world

log = logging.getLogger(__name__)

EPOCH_NS = 1_600_000_000 * 10**9  # stamp of trajectory time 0: fixed, so runs are reproducible
DEFAULT_SECONDS = 60.0
IMU_RATE_HZ = 100.0


def gt_path_for(out_path: str | Path) -> Path:
    """Where the ground truth of a log goes: demo.mcap -> demo.gt_kitti.txt."""
    p = Path(out_path)
    return p.with_name(p.stem + ".gt_kitti.txt")


class _Drive:
    """A seeded drive set up for simulation: trajectory, world, sensor, IMU and scan times."""

    def __init__(
        self,
        world: str,
        sensor: str,
        imu_grade: str,
        seconds: float | None,
        trajectory: str | Path | None,
        seed: int,
        moving_objects: bool,
        max_scans: int | None,
        T_lidar_imu: np.ndarray | None,
        distortion: bool,
        noise: bool,
        start_scan: int = 0,
        mount_tilt_deg: float = 0.0,
        drive_style: str = "drive",
        climb_mps: float = 0.0,
        convoy: int = 0,
        hill_grade: float = 0.0,
        mount_height_m: float | None = None,
    ) -> None:
        check_world(world)
        model = get_sensor(sensor)
        if mount_height_m is not None:
            if not 0.3 <= mount_height_m <= 5.0:
                raise SimulationError(f"mount height must be 0.3..5 m, got {mount_height_m}")
            model = replace(model, mount_height_m=float(mount_height_m))
        self.grade = get_imu_grade(imu_grade)
        if seconds is not None and trajectory is not None:
            raise SimulationError("give either --seconds or --trajectory, not both")
        if max_scans is not None and max_scans <= 0:
            raise SimulationError(f"--max-scans must be > 0, got {max_scans}")
        if start_scan < 0 or (start_scan and trajectory is None):
            raise SimulationError("start_scan needs a trajectory and must be >= 0")
        if drive_style != "drive" and trajectory is not None:
            raise SimulationError(
                f"drive_style {drive_style!r} is for random drives, not a trajectory"
            )
        if world == "tunnel" and trajectory is None and drive_style == "drive":
            drive_style = "straight"  # a tunnel is straight: no bend to read the motion from
        period = model.period_s
        if trajectory is not None:
            traj = kitti_trajectory(trajectory, max_scans, start_scan)
            n_scans = traj.n
        else:
            seconds = DEFAULT_SECONDS if seconds is None else float(seconds)
            if not seconds > 0:
                raise SimulationError(f"--seconds must be > 0, got {seconds}")
            n_scans = int(np.floor(seconds / period + 1e-9))
            if max_scans is not None:
                n_scans = min(n_scans, max_scans)
            if n_scans < 1:
                raise SimulationError(f"--seconds {seconds} is shorter than one sweep ({period} s)")
            traj = car_trajectory(
                n_scans * period + 1.0, seed, model.mount_height_m, style=drive_style
            )
        if climb_mps < 0:
            raise SimulationError(f"climb_mps must be >= 0, got {climb_mps}")
        if climb_mps:
            # Rising only: the road follows the path where the car moves, so one that sank while
            # standing would end up under it.
            traj = traj.climbing(np.random.default_rng([seed, 4]).uniform(0, 1) * climb_mps)
        if not 0.0 <= hill_grade <= 0.3:
            raise SimulationError(f"hill_grade must be a rise over run in 0..0.3, got {hill_grade}")
        if hill_grade:
            traj = traj.hilly(hill_grade, np.random.default_rng([seed, 5]))
        if mount_tilt_deg:
            # A sensor mounted with a small roll and pitch: its motion gains a vertical part.
            roll, pitch = np.deg2rad(
                np.random.default_rng([seed, 3]).uniform(-1, 1, 2) * mount_tilt_deg
            )
            traj = traj.mounted(make_pose(rot_y(pitch) @ rot_x(roll)))
        self.model, self.traj, self.n_scans, self.seed = model, traj, n_scans, seed
        self.world = world
        self.rng = np.random.default_rng([seed, 1])
        env = World(world, traj.path(1.0, model.mount_height_m), seed=seed)
        if isinstance(convoy, bool) or not isinstance(convoy, (int, np.integer)) or convoy < 0:
            raise SimulationError(f"convoy must be a whole number of cars >= 0, got {convoy!r}")
        if convoy and not moving_objects:
            raise SimulationError("convoy cars are moving objects: set moving_objects true")
        # Nothing moves in the tunnel: a car there would give away the motion along its axis;
        # nor among the alike blocks, whose places must differ in nothing.
        cars = moving_objects and world not in ("tunnel", "blocks")
        traffic = Traffic(env, seed, convoy=int(convoy)) if cars else None
        self.lidar = LidarSimulator(model, env, traffic, distortion=distortion, noise=noise)
        imu_rng = np.random.default_rng([seed, 2])
        self.imu = ImuSimulator(self.grade, IMU_RATE_HZ, T_lidar_imu, imu_rng)
        self.t_scan = np.arange(n_scans) * period
        self.stamps = EPOCH_NS + np.round(self.t_scan * 1e9).astype(np.int64)
        self.T_gt = traj.poses(self.t_scan)

    def scan(self, k: int):
        return self.lidar.scan(self.traj, float(self.t_scan[k]), int(self.stamps[k]), self.rng)

    def distance_m(self) -> float:
        return float(np.sum(np.linalg.norm(np.diff(self.T_gt[:, :3, 3], axis=0), axis=1)))


def simulate_log(
    out_path: str | Path,
    world: str = "urban",
    sensor: str = "hdl64e",
    imu_grade: str = "oxts-rt3003",
    seconds: float | None = None,
    trajectory: str | Path | None = None,
    seed: int = 0,
    moving_objects: bool = True,
    max_scans: int | None = None,
    progress: Callable[[int, int], None] | None = None,
    T_lidar_imu: np.ndarray | None = None,
    distortion: bool = True,
    noise: bool = True,
    start_scan: int = 0,
    mount_tilt_deg: float = 0.0,
    drive_style: str = "drive",
    climb_mps: float = 0.0,
    convoy: int = 0,
    hill_grade: float = 0.0,
    drop_every: int = 0,
    mount_height_m: float | None = None,
) -> dict:
    """Simulate LiDAR scans, 100 Hz IMU and ground truth into out_path; returns a summary.

    drop_every: every drop_every-th sweep is missing from the log (a driver that loses sweeps),
    its ground truth too; 0 keeps all.

    start_scan: first pose of the trajectory file used; mount_tilt_deg: the sensor sits with a
    random roll and pitch of up to this many degrees (seeded); drive_style: the random drive's
    kind (motion.car_trajectory: "drive", "turns" or "fast"); climb_mps: the drive rises at a
    steady rate of up to this many m/s (seeded; the world's road follows it where the car
    moves); convoy: this many more cars keep pace with the sensor, ahead, behind or beside it
    (world.Traffic); hill_grade: the path runs over seeded hills of up to this grade, the car
    pitched along its road (Trajectory.hilly); mount_height_m: the sensor's height above the road
    (None: the sensor model's, 1.73 m as on the KITTI car).
    """
    drive = _Drive(
        world, sensor, imu_grade, seconds, trajectory, seed, moving_objects, max_scans,
        T_lidar_imu, distortion, noise, start_scan, mount_tilt_deg, drive_style, climb_mps, convoy,
        hill_grade, mount_height_m,
    )  # fmt: skip
    if drop_every < 0 or drop_every == 1:
        raise SimulationError(f"drop_every must be 0 (none) or >= 2, got {drop_every}")
    model, grade, traj, imu = drive.model, drive.grade, drive.traj, drive.imu
    n_scans, period, stamps, T_gt = drive.n_scans, model.period_s, drive.stamps, drive.T_gt
    # Noise covariances per sample, so a reader can weight the IMU without knowing the grade.
    var_g = (grade.gyro_noise_rad_s_sqrt_hz**2) * IMU_RATE_HZ
    var_a = (grade.accel_noise_m_s2_sqrt_hz**2) * IMU_RATE_HZ
    cov = (np.eye(3) * var_g, np.eye(3) * var_a)
    j = np.arange(
        -int(round(0.5 * period * IMU_RATE_HZ)),
        int(round((drive.t_scan[-1] + 0.5 * period) * IMU_RATE_HZ)) + 1,
    )
    t_imu = j / IMU_RATE_HZ
    imu_stamps = EPOCH_NS + np.round(t_imu * 1e9).astype(np.int64)
    out_path = Path(out_path)
    n_points = 0
    imu_done = 0
    kept = [k for k in range(n_scans) if not drop_every or k % drop_every != drop_every - 1]
    with McapWriter(out_path, compression="zstd") as w:
        for k in kept:
            # IMU up to this scan's stamp first, so a streaming reader sees time order.
            end = int(np.searchsorted(imu_stamps, stamps[k], side="right"))
            if end > imu_done:
                s = imu.sample(traj, t_imu[imu_done:end], imu_stamps[imu_done:end])
                w.write_imu(s.stamp_ns, s.gyro, s.accel, topic="/imu/data", frame_id="imu", cov=cov)
                imu_done = end
            scan = drive.scan(k)
            n_points += len(scan)
            w.write_scan(scan, topic="/velodyne_points", frame_id="lidar")
            w.write_pose(
                stamps[k : k + 1],
                T_gt[k : k + 1],
                topic="/ground_truth",
                frame_id="world",
                child_frame_id="lidar",
            )
            if progress is not None:
                progress(k + 1, n_scans)
        if imu_done < len(t_imu):
            s = imu.sample(traj, t_imu[imu_done:], imu_stamps[imu_done:])
            w.write_imu(s.stamp_ns, s.gyro, s.accel, topic="/imu/data", frame_id="imu", cov=cov)
    gt_path = gt_path_for(out_path)
    write_kitti_poses(gt_path, inv_pose(T_gt[0]) @ T_gt[kept])
    summary = {
        "path": str(out_path),
        "ground_truth": str(gt_path),
        "scans": len(kept),
        "imu_samples": len(t_imu),
        "duration_s": float(n_scans * period),
        "points_per_scan": n_points / n_scans,
        "distance_m": drive.distance_m(),
        "world": world,
        "sensor": model.name,
        "mount_height_m": model.mount_height_m,
        "imu_grade": grade.name,
        "seed": seed,
        "trajectory": None if trajectory is None else str(trajectory),
    }
    log.info("simulated %s: %d scans, %.0f m", out_path, n_scans, summary["distance_m"])
    return summary


def simulate_encoded(
    out_stem: str | Path,
    encoder,
    world: str = "urban",
    sensor: str = "hdl64e",
    seconds: float | None = None,
    trajectory: str | Path | None = None,
    seed: int = 0,
    moving_objects: bool = True,
    max_scans: int | None = None,
    start_scan: int = 0,
    mount_tilt_deg: float = 0.0,
    drive_style: str = "drive",
    climb_mps: float = 0.0,
    convoy: int = 0,
    hill_grade: float = 0.0,
    half: bool = False,
    progress: Callable[[int, int], None] | None = None,
    **_: object,
) -> dict:
    """A drive straight into training matrices: no log, only STEM.images.npy and .motion.npy.

    The same scans as simulate_log with the same arguments (same seeds), encoded as the trainer
    caches them (cnnslam.training.datasets), plus STEM.json with the encoder settings. Writing
    the 2 MB point clouds is the slow part of a log; a training set of many short drives skips it.
    half stores the matrices as float16, half the disk (the trainer reads them as float32).
    """
    from cnnslam.lidar.encoded_set import save_encoded

    drive = _Drive(
        world, sensor, "perfect", seconds, trajectory, seed, moving_objects, max_scans,
        None, True, True, start_scan, mount_tilt_deg, drive_style, climb_mps, convoy, hill_grade,
    )  # fmt: skip
    dtype = np.float16 if half else np.float32
    images = np.empty((drive.n_scans, 3, encoder.n_rings, encoder.cols), dtype)
    for k in range(drive.n_scans):
        images[k] = encoder.encode_scan(drive.scan(k))
        if progress is not None:
            progress(k + 1, drive.n_scans)
    meta = {
        "encoder": encoder.settings.to_dict(),
        "scans": drive.n_scans,
        "distance_m": drive.distance_m(),
        "world": world,
        "sensor": drive.model.name,
        "seed": seed,
        "trajectory": None if trajectory is None else str(trajectory),
        "start_scan": start_scan,
        "mount_tilt_deg": mount_tilt_deg,
        "drive_style": drive_style,
        "climb_mps": climb_mps,
        "convoy": convoy,
        "hill_grade": hill_grade,
    }
    save_encoded(out_stem, images, step_motions(drive.T_gt), meta)
    return meta
