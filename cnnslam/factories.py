# SPDX-License-Identifier: MIT
"""Config sections turned into the plain-argument objects of the library (kiss-icp style)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cnnslam.config import GraphConfig, ImuConfig, InputConfig, MappingConfig, ModelConfig
from cnnslam.errors import CheckpointError, InputError
from cnnslam.geometry import inv_pose, make_pose, rpy_to_matrix
from cnnslam.types import GroundTruth, ImuSamples, Scan

from cnnslam.nn import shipped

SHIPPED_TRANSLATION = shipped.TRANSLATION
SHIPPED_ROTATION = shipped.ROTATION
SHIPPED_REFINER = shipped.REFINER


TRAIN_ONE = " or --model, or train one with `cnnslam train configs/train/default.yaml`"


def _checkpoint(path: str | None, shipped: Path, what: str, key: str, fix: str = TRAIN_ONE):
    """The configured checkpoint, or the shipped one; a CheckpointError saying which config key
    to set when the file is not there."""
    p = Path(path) if path else shipped
    if not p.is_file():
        raise CheckpointError(f"{p}: no {what} model there (set {key}{fix})")
    return p


def translation_model(cfg: ModelConfig):
    """The CNN-t of the config, or the shipped one."""
    from cnnslam.nn.models import TranslationModel

    return TranslationModel.load(
        _checkpoint(cfg.checkpoint, SHIPPED_TRANSLATION, "translation", "model.checkpoint"),
        threads=cfg.threads,
        mirror=cfg.mirror_average,
    )


def translation_refiner(cfg: ModelConfig, first):
    """The refining CNN-t of the config (None when model.refine is off); it must encode the
    scans as the first pass does, since it reads the same matrices warped."""
    from cnnslam.nn.models import TranslationModel

    if not cfg.refine:
        return None
    off = ", or model.refine: false"
    path = _checkpoint(
        cfg.refine_checkpoint,
        SHIPPED_REFINER,
        "refining translation",
        "model.refine_checkpoint",
        off,
    )
    refiner = TranslationModel.load(path, threads=cfg.threads)
    if refiner.settings != first.settings:
        raise CheckpointError(
            f"{path}: the refining model encodes {refiner.settings.to_dict()}, the translation "
            f"model {first.settings.to_dict()} (set model.refine_checkpoint to a refiner of "
            f"that encoding{off})"
        )
    return refiner


def rotation_model(cfg: ModelConfig):
    """The CNN-R of the config, or the shipped one (for logs without IMU)."""
    from cnnslam.nn.models import RotationModel

    return RotationModel.load(
        _checkpoint(
            cfg.rotation_checkpoint, SHIPPED_ROTATION, "rotation", "model.rotation_checkpoint"
        ),
        threads=cfg.threads,
        mirror=cfg.mirror_average,
    )


def classifier_rotation_model(cfg: ModelConfig):
    """The rotation classifiers of the config (one checkpoint per axis)."""
    from cnnslam.nn.models import ClassifierRotationModel

    missing = [p for p in cfg.rotation_classifiers if not Path(p).is_file()]
    if missing:
        raise CheckpointError(f"{missing[0]}: no classifier there (model.rotation_classifiers)")
    return ClassifierRotationModel.load(cfg.rotation_classifiers, threads=cfg.threads)


def ring_filler(cfg: InputConfig):
    """A function that gives every scan a ring index (from the sensor's beam table if needed)."""
    elevations = None
    if cfg.sensor is not None:
        from cnnslam.lidar.sensors import get_sensor

        elevations = get_sensor(cfg.sensor).elevations_deg

    def fill(scan: Scan) -> Scan:
        if scan.ring is not None:
            return scan
        if elevations is None:
            raise InputError(
                "the point clouds have no `ring` field: name the sensor's beam table with "
                "input.sensor (hdl64e, vlp16, vlp32c, os1-64, os1-128)"
            )
        from cnnslam.lidar.rings import rings_from_elevation

        scan.ring = rings_from_elevation(scan.xyz, elevations)
        return scan

    return fill


def pose_graph(cfg: GraphConfig):
    """The GTSAM pose graph with the config's noise and solver settings."""
    from cnnslam.graph import PoseGraph

    return PoseGraph(
        robust_kernel=cfg.robust_kernel,
        robust_threshold=cfg.robust_threshold,
        prior_sigma_rad=cfg.prior_sigma_rad,
        prior_sigma_m=cfg.prior_sigma_m,
        free_rotation_sigma_rad=cfg.free_rotation_sigma_rad,
        mode=cfg.mode,
        max_iterations=cfg.max_iterations,
    )


class ImuRotations:
    """Relative rotations and gravity directions from one log's IMU stream (LiDAR frame)."""

    def __init__(self, cfg: ImuConfig, imu: ImuSamples):
        from cnnslam import imu as imu_lib

        self._lib = imu_lib
        self.cfg = cfg
        self.imu = imu
        self.R_lidar_imu = rpy_to_matrix(*np.radians(cfg.extrinsic_rpy_deg))
        self.T_lidar_imu = make_pose(self.R_lidar_imu, np.asarray(cfg.extrinsic_xyz_m))
        self.bias = imu_lib.estimate_gyro_bias(imu, window_s=cfg.static_init_s)
        self.g_world = np.array([0.0, 0.0, -1.0])  # gravity in the first scan's frame, once seen
        self._params = None

    def between(self, t0_ns: int, t1_ns: int):
        """(R, cov) of the LiDAR from t0 to t1, or None when the IMU has a gap there."""
        off = int(round(self.cfg.time_offset_s * 1e9))
        if self._lib.find_gaps(self.imu, t0_ns + off, t1_ns + off, self.cfg.max_gap_s):
            return None
        return self._lib.integrate_rotation(
            self.imu,
            t0_ns,
            t1_ns,
            bias=self.bias,
            gyro_noise_rad_s_sqrt_hz=self.cfg.gyro_noise_rad_s_sqrt_hz,
            extrinsic_R=self.R_lidar_imu,
            time_offset_s=self.cfg.time_offset_s,
        )

    def gravity(self, t_ns: int, velocity_m_s: np.ndarray | None = None):
        """Unit gravity direction in the LiDAR frame at t, or None while accelerating."""
        return self._lib.gravity_direction(
            self.imu,
            t_ns,
            tolerance_m_s2=self.cfg.gravity_accel_tolerance_m_s2,
            gravity_m_s2=self.cfg.gravity_m_s2,
            extrinsic_R=self.R_lidar_imu,
            time_offset_s=self.cfg.time_offset_s,
            velocity_m_s=velocity_m_s,
        )

    def preintegrated(self, t0_ns: int, t1_ns: int):
        """Full-IMU mode: the preintegrated measurement between two scans."""
        if self._params is None:
            self._params = self._lib.preintegration_params(
                gravity_m_s2=self.cfg.gravity_m_s2,
                gyro_noise_rad_s_sqrt_hz=self.cfg.gyro_noise_rad_s_sqrt_hz,
                accel_noise_m_s2_sqrt_hz=self.cfg.accel_noise_m_s2_sqrt_hz,
                T_lidar_imu=self.T_lidar_imu,
                gravity_dir_world=self.g_world,
            )
        bias = None if self.bias is None else np.concatenate([np.zeros(3), self.bias])
        return self._lib.preintegrate(
            self.imu, t0_ns, t1_ns, self._params, bias=bias, time_offset_s=self.cfg.time_offset_s
        )


def imu_rotations(cfg: ImuConfig, imu: ImuSamples | None) -> ImuRotations | None:
    if imu is None or len(imu) < 2:
        return None
    return ImuRotations(cfg, imu)


def voxel_map(cfg: MappingConfig):
    from cnnslam.mapping import VoxelMap

    return VoxelMap(
        voxel_size_m=cfg.voxel_size_m,
        max_points=cfg.max_points,
        min_range_m=cfg.min_range_m,
        max_range_m=cfg.max_range_m,
    )


def scan_store(folder, cfg: MappingConfig):
    from cnnslam.mapping import ScanStore

    return ScanStore(folder, cfg.max_range_m)


def thin_scan(xyz: np.ndarray, intensity: np.ndarray | None, cfg: MappingConfig):
    from cnnslam.mapping import thin_scan as run

    return run(xyz, intensity, cfg.voxel_size_m, cfg.min_range_m, cfg.max_range_m)


def deskew(xyz: np.ndarray, point_time: np.ndarray, motion: np.ndarray, period_s: float):
    from cnnslam.mapping import deskew as run

    return run(xyz, point_time, motion, scan_period_s=period_s)


def ground_truth_at(gt: GroundTruth, stamps_ns: np.ndarray) -> np.ndarray:
    """Ground truth at the scan stamps, in the frame of the first scan."""
    from cnnslam.geometry import interpolate_poses

    T = interpolate_poses(gt.stamp_ns, gt.T, stamps_ns)
    return inv_pose(T[0]) @ T


def quick_evaluation(gt: np.ndarray, est: np.ndarray) -> dict:
    """KITTI t_err / r_err (LiDAR frame), ATE and end drift of a run against its ground truth."""
    from cnnslam.evaluation import ate, kitti_odometry_error, rpe

    k = kitti_odometry_error(gt, est)
    a = ate(gt, est, align="se3")
    r = rpe(gt, est)
    dist = float(np.linalg.norm(np.diff(gt[:, :3, 3], axis=0), axis=1).sum())
    drift = float(np.linalg.norm(gt[-1, :3, 3] - est[-1, :3, 3]))
    return {
        "t_err_pct": float(k.t_err_pct),
        "r_err_deg_100m": float(k.r_err_deg_100m),
        "kitti_segments": int(k.num_segments),
        "ate_rmse_m": float(a.stats.rmse),
        "rpe_translation_rmse_m": float(r.translation_m.rmse),
        "rpe_rotation_rmse_deg": float(r.rotation_deg.rmse),
        "end_drift_pct": 100.0 * drift / max(dist, 1e-9),
        "gt_distance_m": dist,
    }


def write_map(path: Path, xyz: np.ndarray, intensity: np.ndarray, color: str) -> None:
    from cnnslam.io.ply import colorize, write_ply

    values = intensity if color == "intensity" else xyz[:, 2]
    write_ply(path, xyz, intensity=intensity, rgb=colorize(values, color))


def top_view(path: Path, poses: np.ndarray, xyz: np.ndarray | None, gt: np.ndarray | None):
    from cnnslam.visualization import top_view as draw

    draw(path, poses, xyz, gt)
