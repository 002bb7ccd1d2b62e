# SPDX-License-Identifier: MIT
"""Every default of the system, in typed sections with units; a YAML file overrides any subset."""

from __future__ import annotations

from pathlib import Path
from typing import Literal

import yaml
from pydantic import BaseModel, ConfigDict, ValidationError

from cnnslam.errors import ConfigError


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid")


class InputConfig(_Section):
    lidar_topic: str | None = None  # None: the one PointCloud2 topic of the log
    imu_topic: str | None = None  # None: the one sensor_msgs/Imu topic, if any
    gt_topic: str | None = None  # None: the one PoseStamped/Odometry topic, if any
    max_scans: int | None = None  # stop after this many scans (None: all)
    skip_scans: int = 0  # scans dropped at the start of the log
    min_points_per_scan: int = 1000  # emptier scans are skipped with a warning
    sensor: str | None = None  # beam table (hdl64e, vlp16, ...) for logs whose clouds lack `ring`


class EncodingConfig(_Section):
    """Paper Sec. III-A."""

    horizontal_resolution_deg: float = 1.0  # R: width of a polar cone (0.2 for the classifier)
    height_norm_m: float = 3.0  # H: the height channel is divided by it
    min_depth_m: float = 1.0  # horizontal depth floor before log scaling
    horizontal_fov_deg: float = 360.0


class ModelConfig(_Section):
    checkpoint: str | None = None  # None: the translation model shipped in cnnslam/weights
    rotation_checkpoint: str | None = None  # None: shipped rotation model (used without IMU)
    # Without IMU: rotation classifiers (paper Sec. III-C), one checkpoint per axis; the axes
    # they leave out from the rotation model. [] : the rotation model alone (0.3-1 s a scan more)
    rotation_classifiers: list[str] = []
    device: str = "cpu"
    # torch intra-op threads on the CPU; 1 is fastest end to end: the reader and the map keeper
    # threads use the other core (tools/bench_pipeline.py: 18.0 scans/s with 1, 16.5 with 2)
    threads: int = 1
    # Each estimate the mean of the networks on the scans and on their mirror image (y -> -y):
    # twice the CNN time for less scene-dependent error (weights README)
    mirror_average: bool = False
    # A second pass of the translation: the older frames warped into the current one by the
    # first estimate and its rotation, a refining CNN-t reads the motion left (weights README,
    # session 31). refine_checkpoint None: the shipped cnn_t_refine.pt.
    refine: bool = True
    refine_checkpoint: str | None = None


class ImuConfig(_Section):
    time_offset_s: float = 0.0  # t_imu = t_lidar + offset
    # Rotation of the IMU frame in the LiDAR frame, roll/pitch/yaw in degrees, and its translation.
    extrinsic_rpy_deg: tuple[float, float, float] = (0.0, 0.0, 0.0)
    extrinsic_xyz_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    gyro_noise_rad_s_sqrt_hz: float = 1.7e-4  # white noise density used for the rotation covariance
    gyro_bias_rw_rad_s2_sqrt_hz: float = 2.0e-5
    accel_noise_m_s2_sqrt_hz: float = 2.0e-3
    accel_bias_rw_m_s3_sqrt_hz: float = 3.0e-4
    static_init_s: float = 1.0  # leading window used to estimate the gyro bias when still
    gravity_m_s2: float = 9.80665
    max_gap_s: float = 0.05  # longer holes in the IMU stream count as gaps
    use_gravity: bool = True  # roll/pitch factors from the accelerometer when not accelerating
    gravity_accel_tolerance_m_s2: float = 0.3  # |a| - g beyond this: no gravity factor
    gravity_sigma_rad: float = (
        0.05  # unmodelled forward acceleration of 0.5 m/s^2 tilts it 0.05 rad
    )


class GraphConfig(_Section):
    mode: Literal["batch", "incremental"] = "batch"  # LM over all scans, or iSAM2 as scans arrive
    imu_mode: Literal["rotation", "preintegration"] = (
        "rotation"  # paper's rotation factors or full IMU
    )
    robust_kernel: Literal["none", "huber", "cauchy"] = "huber"
    robust_threshold: float = 1.345  # in units of sigma
    translation_sigma_floor_m: float = 0.01  # lower bound of the CNN's per-axis sigma
    rotation_sigma_floor_rad: float = 1e-4
    prior_sigma_rad: float = 1e-4  # prior on the first pose
    prior_sigma_m: float = 1e-4
    free_rotation_sigma_rad: float = 10.0  # rotation block of translation factors: uninformative
    max_iterations: int = 100


class MappingConfig(_Section):
    voxel_size_m: float = 0.2  # one point kept per voxel
    max_points: int = 20_000_000  # hard bound on the map's memory
    max_range_m: float = 80.0
    min_range_m: float = 2.0  # drops returns from the vehicle itself
    deskew: bool = True  # motion-compensate with per-point time when the log has it
    scan_stride: int = 1  # every k-th scan goes into the map
    color: Literal["intensity", "height"] = "intensity"


class OutputConfig(_Section):
    write_map: bool = True
    write_picture: bool = True


class Config(_Section):
    input: InputConfig = InputConfig()
    encoding: EncodingConfig = EncodingConfig()
    model: ModelConfig = ModelConfig()
    imu: ImuConfig = ImuConfig()
    graph: GraphConfig = GraphConfig()
    mapping: MappingConfig = MappingConfig()
    output: OutputConfig = OutputConfig()


def read_yaml_mapping(path: str | Path, what: str = "config file") -> dict:
    """The mapping a YAML file holds; ConfigError naming the file when it is missing or not one."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{path}: {what} not found")
    try:
        data = yaml.safe_load(path.read_text()) or {}
    except yaml.YAMLError as e:
        raise ConfigError(f"{path}: not valid YAML ({e})") from None
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: expected a mapping of sections, found {type(data).__name__}")
    return data


def validate(model: type[BaseModel], data: dict, where: str):
    """data as the pydantic model, or its first problem as a one-line ConfigError."""
    try:
        return model.model_validate(data)
    except ValidationError as e:
        err = e.errors()[0]
        field = ".".join(str(x) for x in err["loc"])
        raise ConfigError(f"{where}: {field}: {err['msg']}") from None


def load_config(path: str | Path | None = None, overrides: dict | None = None) -> Config:
    """Defaults, updated by a YAML file and then by a nested dict of overrides."""
    data: dict = read_yaml_mapping(path) if path is not None else {}
    for section, values in (overrides or {}).items():
        data.setdefault(section, {}).update(values)
    return validate(Config, data, str(path or "config"))


def dump_config(config: Config) -> str:
    """The config as YAML, every field present."""
    return yaml.safe_dump(config.model_dump(mode="json"), sort_keys=False)
