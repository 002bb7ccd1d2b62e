# SPDX-License-Identifier: MIT
"""Every default of the system, in typed sections with units; a YAML file overrides any subset."""

from __future__ import annotations

from pathlib import Path
from typing import Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from cnnslam.errors import ConfigError


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid")


def _opt(default, meaning: str):
    """A field whose meaning (with its unit) dump-config prints beside it."""
    return Field(default, description=meaning)


class InputConfig(_Section):
    lidar_topic: str | None = _opt(None, "PointCloud2 topic; null: the only one in the log")
    imu_topic: str | None = _opt(None, "sensor_msgs/Imu topic; null: the only one, if any")
    gt_topic: str | None = _opt(None, "ground-truth PoseStamped/Odometry topic; null: the only one")
    max_scans: int | None = _opt(None, "stop after this many scans; null: all")
    skip_scans: int = _opt(0, "scans dropped at the start of the log")
    min_points_per_scan: int = _opt(1000, "emptier scans are skipped with a warning")
    sensor: str | None = _opt(
        None,
        "beam table (hdl64e, vlp16, vlp32c, os1-64, os1-128) for clouds without a ring field; "
        "null: recovered from the point order or the elevation angles",
    )


class ModelConfig(_Section):
    checkpoint: str | None = _opt(
        None, "CNN-t checkpoint; null: the shipped one of the sensor's beam count (cnn_t*.pt)"
    )
    rotation_checkpoint: str | None = _opt(
        None, "CNN-R checkpoint for logs without IMU; null: the shipped cnn_r.pt"
    )
    rotation_classifiers: list[str] = _opt(
        [],
        "without IMU: roll/pitch/yaw classifier checkpoints (paper Sec. III-C), one per axis; "
        "[]: CNN-R alone",
    )
    threads: int = _opt(
        1, "torch intra-op threads; 1 leaves the other core to the reader and map threads"
    )
    mirror_average: bool = _opt(
        False, "each estimate the mean over the scans and their mirror image (2x CNN time)"
    )
    refine: bool = _opt(
        True,
        "second CNN-t pass on the older frames warped by the first estimate; with registration "
        "only on the steps it cannot fix (degenerate or rejected)",
    )
    refine_checkpoint: str | None = _opt(
        None, "refining CNN-t; null: the shipped cnn_t_refine.pt (64 beams; other sensors: none)"
    )


class OdometryConfig(_Section):
    registration: bool = _opt(
        True,
        "refine each CNN + IMU step by scan-to-map registration (small_gicp); false: CNN + IMU "
        "odometry alone (with graph.imu_mode: rotation, the paper's)",
    )
    translation_sigma_floor_m: float = _opt(
        0.01, "m, lower bound of the CNN-t's per-axis sigma (its learned variance)"
    )
    rotation_sigma_floor_rad: float = _opt(
        1e-5, "rad, lower bound of the IMU rotation's sigma per step"
    )
    fallback_sigma_m: float = _opt(
        0.5,
        "m, per-axis sigma of the constant-velocity translation used where no CNN-t fits the "
        "sensor",
    )


class RegistrationConfig(_Section):
    downsample_m: float = _opt(0.6, "m, voxel of the scan's downsampling before registration")
    map_voxel_m: float = _opt(1.0, "m, voxel of the local Gaussian map (VGICP)")
    map_horizon_scans: int = _opt(
        100, "scans after which a voxel no scan touched leaves the local map"
    )
    min_range_m: float = _opt(2.0, "m, nearer returns (the vehicle itself) are not registered")
    max_range_m: float = _opt(100.0, "m, farther returns are not registered")
    max_correspondence_m: float = _opt(1.0, "m, farthest point-to-voxel match")
    max_iterations: int = _opt(20, "Gauss-Newton iterations at most")
    num_neighbors: int = _opt(10, "neighbours for each point's covariance")
    min_inlier_fraction: float = _opt(
        0.3, "results where fewer of the scan's points matched the map are rejected"
    )
    max_jump_m: float = _opt(2.0, "m, results farther from the prediction are rejected")
    max_jump_deg: float = _opt(5.0, "deg, results turned farther from the prediction are rejected")
    information_scale: float = _opt(
        1.0, "the registration Hessian times this is the factor's information"
    )
    degeneracy_ratio: float = _opt(
        0.01,
        "translation directions that the scan's surface normals face less than this fraction "
        "of the most-faced one are left to the CNN and IMU (a tunnel's axis)",
    )
    min_point_share: float = _opt(
        0.25,
        "scans left with fewer points than this share of the recent scans' (a sensor blinded "
        "by a passing truck) are not registered: the CNN and IMU hold the step",
    )
    threads: int = _opt(2, "OpenMP threads of small_gicp")


class ImuConfig(_Section):
    time_offset_s: float = _opt(0.0, "s, t_imu = t_lidar + offset")
    extrinsic_rpy_deg: tuple[float, float, float] = _opt(
        (0.0, 0.0, 0.0), "deg, roll/pitch/yaw of the IMU frame in the LiDAR frame"
    )
    extrinsic_xyz_m: tuple[float, float, float] = _opt(
        (0.0, 0.0, 0.0), "m, position of the IMU in the LiDAR frame"
    )
    gyro_noise_rad_s_sqrt_hz: float = _opt(1.7e-4, "rad/s/sqrt(Hz), gyro white noise density")
    gyro_bias_rw_rad_s2_sqrt_hz: float = _opt(
        2.0e-5, "rad/s^2/sqrt(Hz), gyro bias random walk (graph.imu_mode: preintegration)"
    )
    accel_noise_m_s2_sqrt_hz: float = _opt(2.0e-3, "m/s^2/sqrt(Hz), accelerometer white noise")
    accel_bias_rw_m_s3_sqrt_hz: float = _opt(
        3.0e-4, "m/s^3/sqrt(Hz), accelerometer bias random walk (preintegration)"
    )
    static_init_s: float = _opt(1.0, "s, leading window for the gyro bias when still")
    gravity_m_s2: float = _opt(9.80665, "m/s^2")
    max_gap_s: float = _opt(0.05, "s, longer holes in the IMU stream count as gaps")
    use_gravity: bool = _opt(
        True, "roll/pitch factors from the accelerometer when not accelerating"
    )
    gravity_accel_tolerance_m_s2: float = _opt(0.3, "m/s^2, |a| - g beyond this: no gravity factor")
    gravity_sigma_rad: float = _opt(
        0.05, "rad, gravity factor sigma (0.5 m/s^2 of unmodelled acceleration tilts it 0.05)"
    )


class GraphConfig(_Section):
    mode: Literal["batch", "incremental"] = _opt(
        "batch", "batch: Levenberg-Marquardt over all scans; incremental: iSAM2 as scans arrive"
    )
    imu_mode: Literal["rotation", "preintegration"] = _opt(
        "preintegration",
        "preintegration: full IMU factors with velocity and bias states, which hold the "
        "directions the registration cannot see (a tunnel's axis); rotation: the paper's IMU "
        "rotation factors, the CNN-t holding those directions",
    )
    robust_kernel: Literal["none", "huber", "cauchy"] = _opt("huber", "kernel of every factor")
    robust_threshold: float = _opt(1.345, "sigmas, where the robust kernel starts")
    prior_sigma_rad: float = _opt(1e-4, "rad, prior on the first pose's rotation")
    prior_sigma_m: float = _opt(1e-4, "m, prior on the first pose's position")
    tilt_prior_sigma_rad: float | None = _opt(
        0.1,
        "rad, prior on the first pose's roll and pitch in preintegration mode, where the IMU "
        "finds the direction of gravity; null: held as tightly as its yaw",
    )
    free_rotation_sigma_rad: float = _opt(
        10.0, "rad, rotation block of the CNN-t factors: uninformative"
    )
    max_iterations: int = _opt(100, "Levenberg-Marquardt iterations at most")


class LoopsConfig(_Section):
    enabled: bool = _opt(True, "close loops where the drive comes back to a place")
    local_map_distance_m: float = _opt(
        20.0, "m of odometry path whose thinned sweeps make one local map (a place)"
    )
    local_map_voxel_m: float = _opt(0.5, "m, one point per voxel of a local map")
    density_map_resolution_m: float = _opt(
        0.5, "m, cell of the bird's-eye density image the descriptor (MapClosures) is made of"
    )
    density_threshold: float = _opt(
        0.05, "density image cells below this fraction of the densest are empty"
    )
    hamming_distance_threshold: int = _opt(
        40,
        "bits, farthest ORB descriptor match between two density images (MapClosures' 50 finds "
        "more places but its search costs a query ~0.3 s once the database holds a few dozen maps)",
    )
    min_descriptor_inliers: int = _opt(
        5, "matched features that agree on one alignment needed for a candidate"
    )
    max_candidates_per_map: int = _opt(
        3, "candidates verified per local map at most, the best-scored first"
    )
    coarse_voxel_m: float = _opt(1.0, "m, downsampling of the first verification registration")
    coarse_correspondence_m: float = _opt(
        3.0, "m, farthest match of the first registration (the descriptor's alignment is coarse)"
    )
    fine_voxel_m: float = _opt(0.5, "m, downsampling of the second verification registration")
    fine_correspondence_m: float = _opt(1.0, "m, farthest match of the second registration")
    max_iterations: int = _opt(30, "Gauss-Newton iterations of each registration at most")
    num_neighbors: int = _opt(10, "neighbours for each point's covariance")
    min_overlap: float = _opt(
        0.4, "fraction of the smaller local map matched after registration, at least"
    )
    drift_fraction: float = _opt(
        0.03, "drift budget: the odometry may be off by this fraction of the path between ends"
    )
    drift_base_m: float = _opt(1.0, "m, drift budget at any path length")
    drift_deg_per_100m: float = _opt(1.0, "deg per 100 m of path, heading drift budget")
    drift_base_deg: float = _opt(2.0, "deg, heading drift budget at any path length")
    descriptor_margin_m: float = _opt(
        3.0,
        "m beyond the drift budget a descriptor alignment may lie and still be registered",
    )
    information_scale: float = _opt(
        1.0, "the verification Hessian times this is the loop factor's information"
    )
    min_sigma_m: float = _opt(
        1e-4, "m, the loop factor's information is scaled down until no sigma is below this"
    )
    min_sigma_deg: float = _opt(1e-4, "deg, the same floor for the rotation")
    degeneracy_ratio: float = _opt(
        0.02, "loop translation directions weaker than this fraction of the strongest are dropped"
    )
    threads: int = _opt(2, "OpenMP threads of small_gicp in the verification")


class MappingConfig(_Section):
    voxel_size_m: float = _opt(0.2, "m, one point kept per voxel of the map")
    max_points: int = _opt(20_000_000, "hard bound on the map's points (memory)")
    max_range_m: float = _opt(80.0, "m, farther returns stay out of the map")
    min_range_m: float = _opt(2.0, "m, nearer returns (the vehicle itself) stay out")
    deskew: bool = _opt(True, "motion-compensate each sweep with its per-point time, if any")
    scan_stride: int = _opt(1, "every k-th scan goes into the map")
    color: Literal["intensity", "height"] = _opt("intensity", "colour of the PLY points")


class OutputConfig(_Section):
    write_map: bool = _opt(True, "write map.ply")
    write_picture: bool = _opt(True, "write map_topview.png")


class Config(_Section):
    input: InputConfig = InputConfig()
    model: ModelConfig = ModelConfig()
    odometry: OdometryConfig = OdometryConfig()
    registration: RegistrationConfig = RegistrationConfig()
    imu: ImuConfig = ImuConfig()
    graph: GraphConfig = GraphConfig()
    loops: LoopsConfig = LoopsConfig()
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
        mark = getattr(e, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(e, "problem", None) or type(e).__name__
        raise ConfigError(f"{path}: not valid YAML{where}: {problem}") from None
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
    """The config as YAML, every field present, each with its meaning and unit as a comment."""
    lines = []
    for name, section in config:
        lines.append(f"{name}:")
        for key, info in type(section).model_fields.items():
            value = yaml.safe_dump(
                {key: section.model_dump(mode="json")[key]}, default_flow_style=True, width=10**6
            ).strip()[1:-1]
            comment = f"  # {info.description}" if info.description else ""
            lines.append(f"  {value}{comment}")
    return "\n".join(lines) + "\n"
