# SPDX-License-Identifier: MIT
"""Peer odometry on a log, for the benchmark: KISS-ICP, GenZ-ICP, small_gicp frame-to-frame
GICP, small_gicp scan-to-map VGICP, and KISS-SLAM (KISS-ICP with MapClosures loop closure).

The peers are benchmark-only dependencies (pyproject extra `bench`), imported inside the
functions that run them, so this module imports without them. Each run reads the scans with
cnnslam's own reader and returns the poses of the LiDAR at the scan stamps in the frame of the
first scan, plus the time spent inside the peer (log reading and decoding excluded), so the
figures compare with `Mapper` on the same scans in the same process.
"""

from __future__ import annotations

import time
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from cnnslam.geometry import (
    interpolate_pose,
    interpolate_poses,
    inv_pose,
    make_pose,
    rigid,
    rotation_angle,
    step_motions,
)
from cnnslam.io.registry import open_log

DEFAULT_THREADS = 2

# small_gicp settings: the library defaults of its Python `align` (GICP, 0.25 m voxels, 1 m
# correspondences), with 10 neighbours for the covariances as in its odometry example.
GICP_DOWNSAMPLING_M = 0.25
GICP_MAX_CORRESPONDENCE_M = 1.0
GICP_NUM_NEIGHBORS = 10
# small_gicp scan-to-map VGICP: the scan downsampled to 0.5 m against a Gaussian voxel map
# (1 m voxels) of the earlier scans, voxels untouched for 100 scans dropped: the settings of
# cnnslam's own registration (config `registration`), without the CNN and the IMU.
VGICP_DOWNSAMPLING_M = 0.5
VGICP_MAP_VOXEL_M = 1.0
VGICP_MAP_HORIZON = 100
VGICP_MAX_CORRESPONDENCE_M = 1.0
VGICP_MAX_JUMP_M, VGICP_MAX_JUMP_DEG = 2.0, 5.0  # farther from the guess: the guess is kept
# GenZ-ICP: its packaged preset for outdoor drives (0.6 m voxels, 3000 points a scan).
GENZ_PRESET = "outdoor"


@dataclass
class PeerRun:
    """Poses of one peer on one log and the time it took."""

    name: str
    poses: np.ndarray  # (K, 4, 4): LiDAR at scan k in the frame of scan 0
    stamps_ns: np.ndarray  # (K,) int64
    seconds: float  # inside the peer only
    extra: dict = field(default_factory=dict)  # per-peer figures (VGICP: information ratios)

    @property
    def scans(self) -> int:
        return int(len(self.poses))

    @property
    def scans_per_s(self) -> float:
        return self.scans / max(self.seconds, 1e-9)


# Trajectory helpers shared with the benchmark ------------------------------------------------


def compose(translations: Iterable[np.ndarray], rotations: Iterable[np.ndarray]) -> np.ndarray:
    """T_n = T_{n-1} [R_n | t_n], T_0 = I."""
    T = [np.eye(4)]
    for R, t in zip(rotations, translations, strict=True):
        T.append(T[-1] @ make_pose(R, t))
    return np.asarray(T)


def path_length_m(T: np.ndarray) -> float:
    """Length (m) of the path through the positions of poses T (K, 4, 4)."""
    return float(np.linalg.norm(np.diff(T[:, :3, 3], axis=0), axis=1).sum())


def log_ground_truth(log_path: str | Path, n: int | None = None) -> np.ndarray:
    """LiDAR-frame ground truth of a log at its scan stamps (first = identity): LOG.gt_kitti.txt
    beside it when there is one (what `cnnslam simulate` writes), else the log's own topic."""
    from cnnslam.io.trajectory import read_kitti_poses

    log_path = Path(log_path)
    gt_file = log_path.parent / f"{log_path.stem}.gt_kitti.txt"
    if gt_file.is_file():
        T = read_kitti_poses(gt_file)
    else:
        from cnnslam.evaluation.summary import ground_truth_at

        reader = open_log(log_path)
        stamps = np.array([s.stamp_ns for s in reader], dtype=np.int64)
        T = ground_truth_at(reader.ground_truth(), stamps)
    return T if n is None else T[:n]


def on_true_rotations(gt: np.ndarray, poses: np.ndarray) -> tuple[np.ndarray, float]:
    """The peer's frame-to-frame translations on the ground-truth rotations, T_n = T_{n-1}
    [R_gt | t_peer] (the CNN-t protocol, so the two compare), and its path length over the
    true one: how well the scans hold the translation."""
    step, true = step_motions(poses)[1:], step_motions(gt)[1:]
    T = compose(step[:, :3, 3], true[:, :3, :3])
    return T, path_length_m(poses) / path_length_m(gt)


def frame_agreement(est: np.ndarray, ref: np.ndarray) -> dict:
    """How far the frame-to-frame translations of poses est (K, 4, 4) are from those of a
    reference trajectory ref on the same scans, where there is no ground truth: the median over
    frames of |t_est - t_ref| / |t_ref| (the step vectors) and of ||t_est| - |t_ref|| / |t_ref|
    (the step lengths), in %, and the path length of est over that of ref. Frames where the
    reference stands still (step < 1 cm) are left out of the medians."""
    if len(est) != len(ref):
        raise ValueError(f"{len(est)} poses against {len(ref)} reference poses")
    t_est = step_motions(est)[1:, :3, 3]
    t_ref = step_motions(ref)[1:, :3, 3]
    n_ref = np.linalg.norm(t_ref, axis=1)
    moving = n_ref >= 0.01
    if not moving.any():
        return {"median_step_pct": None, "median_length_pct": None, "path_ratio": None}
    vec = np.linalg.norm(t_est - t_ref, axis=1)[moving] / n_ref[moving]
    length = np.abs(np.linalg.norm(t_est, axis=1)[moving] - n_ref[moving]) / n_ref[moving]
    return {
        "median_step_pct": float(100.0 * np.median(vec)),
        "median_length_pct": float(100.0 * np.median(length)),
        "path_ratio": path_length_m(est) / max(path_length_m(ref), 1e-12),
        "frames": int(moving.sum()),
    }


def pose_times_ns(stamp_ns: int, point_time_s: np.ndarray | None, fraction: float) -> int:
    """The time of the pose a deskewing peer returns for a scan: the point at `fraction` of the
    way from the scan's first to its last point time (KISS-ICP: 1, its last point; GenZ-ICP: 0.5,
    the middle); the scan stamp where the scan has no point times."""
    if point_time_s is None or len(point_time_s) == 0:
        return int(stamp_ns)
    t0, t1 = float(np.min(point_time_s)), float(np.max(point_time_s))
    return int(stamp_ns) + int(round((t0 + fraction * (t1 - t0)) * 1e9))


def at_scan_stamps(poses: np.ndarray, pose_ns: np.ndarray, stamps_ns: np.ndarray) -> np.ndarray:
    """Poses held at times pose_ns brought back to the scan stamps (the convention of the ground
    truth and of cnnslam) by interpolating along the trajectory, first pose = identity. A stamp
    before the first pose time (the first scan's, where poses hold at the last point) takes the
    first step's motion backwards."""
    pose_ns = np.asarray(pose_ns, dtype=np.int64)
    stamps_ns = np.asarray(stamps_ns, dtype=np.int64)
    if len(poses) < 2 or np.all(pose_ns == stamps_ns):
        return poses
    if stamps_ns[0] < pose_ns[0] and pose_ns[1] > pose_ns[0]:
        a = (stamps_ns[0] - pose_ns[0]) / (pose_ns[1] - pose_ns[0])  # < 0: extrapolated
        first = interpolate_pose(poses[0], poses[1], float(a))
        poses = np.concatenate([first[None], poses])
        pose_ns = np.concatenate([stamps_ns[:1], pose_ns])
    T = interpolate_poses(pose_ns, poses, stamps_ns)
    return inv_pose(T[0]) @ T


# The peers -----------------------------------------------------------------------------------


def iter_scans(log_path: str | Path, max_scans: int | None = None):
    """Scans of a log in time order, at most max_scans of them."""
    reader = open_log(log_path)
    try:
        for k, scan in enumerate(reader):
            if max_scans is not None and k >= max_scans:
                break
            yield scan
    finally:
        if hasattr(reader, "close"):
            reader.close()


def kiss_icp_config(threads: int = DEFAULT_THREADS, deskew: bool = True):
    """KISS-ICP's defaults (max range 100 m, voxel 1 m), with the thread count pinned."""
    from kiss_icp.config import load_config

    cfg = load_config(None)
    cfg.data.deskew = deskew
    cfg.registration.max_num_threads = threads
    return cfg


def run_kiss_icp(
    log_path: str | Path,
    max_scans: int | None = None,
    threads: int = DEFAULT_THREADS,
    deskew: bool = True,
) -> PeerRun:
    """KISS-ICP (scan-to-local-map ICP with constant-velocity deskewing) over a log."""
    from kiss_icp.kiss_icp import KissICP

    odometry = KissICP(kiss_icp_config(threads, deskew))
    poses, stamps, pose_ns = [], [], []
    seconds = 0.0
    for scan in iter_scans(log_path, max_scans):
        xyz = np.asarray(scan.xyz, dtype=np.float64)
        times = _point_times(scan, len(xyz))
        # KISS-ICP min/max-normalises the per-point times itself and deskews every scan to its
        # *last* point; with deskew off (or no times) the scan is taken as it is.
        t0 = time.perf_counter()
        odometry.register_frame(xyz, times)
        seconds += time.perf_counter() - t0
        poses.append(odometry.last_pose.copy())
        stamps.append(scan.stamp_ns)
        pose_ns.append(pose_times_ns(scan.stamp_ns, times if deskew else None, 1.0))
    stamps_ns = np.asarray(stamps, dtype=np.int64)
    T = at_scan_stamps(np.asarray(poses), np.asarray(pose_ns, np.int64), stamps_ns)
    return PeerRun("KISS-ICP", T, stamps_ns, seconds)


def run_kiss_slam(
    log_path: str | Path,
    max_scans: int | None = None,
    threads: int = DEFAULT_THREADS,
) -> PeerRun:
    """KISS-SLAM (KISS-ICP odometry in 100 m local maps, MapClosures candidates verified by
    overlap, a pose graph of the local maps, then its per-scan optimisation) over a log, with
    its packaged defaults; the steps of its own pipeline's run."""
    from kiss_slam.config import load_config
    from kiss_slam.slam import KissSLAM

    cfg = load_config(None)
    cfg.odometry.registration.max_num_threads = threads
    slam = KissSLAM(cfg)
    stamps, pose_ns = [], []
    seconds = 0.0
    for scan in iter_scans(log_path, max_scans):
        xyz = np.asarray(scan.xyz, dtype=np.float64)
        times = _point_times(scan, len(xyz))
        t0 = time.perf_counter()
        slam.process_scan(xyz, times)
        seconds += time.perf_counter() - t0
        stamps.append(scan.stamp_ns)
        pose_ns.append(pose_times_ns(scan.stamp_ns, times, 1.0))  # KISS-ICP's: the last point
    t0 = time.perf_counter()
    slam.generate_new_node()
    slam.local_map_graph.erase_last_local_map()
    poses, _ = slam.fine_grained_optimization()
    seconds += time.perf_counter() - t0
    stamps_ns = np.asarray(stamps, dtype=np.int64)
    T = at_scan_stamps(np.asarray(poses), np.asarray(pose_ns, np.int64), stamps_ns)
    return PeerRun("KISS-SLAM", T, stamps_ns, seconds, {"closures": len(slam.closures)})


def _point_times(scan, n: int) -> np.ndarray:
    """The scan's per-point times (s), or an empty array where it has none."""
    if scan.point_time is None or len(scan.point_time) != n:
        return np.zeros(0)
    return np.asarray(scan.point_time, dtype=np.float64)


def genz_icp_config(preset: str = GENZ_PRESET, deskew: bool = True):
    """GenZ-ICP's packaged preset (`outdoor`: range 0.5-100 m, 0.6 m voxels), deskew on."""
    from genz_icp.config import load_config

    cfg = load_config(Path(preset))
    cfg.data.deskew = deskew
    return cfg


def run_genz_icp(
    log_path: str | Path,
    max_scans: int | None = None,
    threads: int = DEFAULT_THREADS,
    deskew: bool = True,
    preset: str = GENZ_PRESET,
) -> PeerRun:
    """GenZ-ICP (degeneracy-robust scan-to-map ICP: point-to-plane and point-to-point terms
    weighted by planarity, constant-velocity deskewing) over a log.

    threads: unused, GenZ-ICP's Python package runs on one thread (its config's
    max_num_threads reaches nothing)."""
    from genz_icp.genz_icp import GenZICP

    del threads
    odometry = GenZICP(genz_icp_config(preset, deskew))
    poses, stamps, pose_ns = [], [], []
    seconds = 0.0
    for scan in iter_scans(log_path, max_scans):
        xyz = np.asarray(scan.xyz, dtype=np.float64)
        times = _point_times(scan, len(xyz))
        # GenZ-ICP (KISS-ICP 0.x's deskewing) takes times in [0, 1] and deskews to 0.5.
        span = float(np.ptp(times)) if len(times) else 0.0
        norm = (times - times.min()) / span if span > 0 else np.zeros(0)
        t0 = time.perf_counter()
        odometry.register_frame(xyz, norm if deskew else None)
        seconds += time.perf_counter() - t0
        poses.append(odometry.last_pose.copy())
        stamps.append(scan.stamp_ns)
        pose_ns.append(pose_times_ns(scan.stamp_ns, times if deskew else None, 0.5))
    stamps_ns = np.asarray(stamps, dtype=np.int64)
    T = at_scan_stamps(np.asarray(poses), np.asarray(pose_ns, np.int64), stamps_ns)
    return PeerRun("GenZ-ICP", T, stamps_ns, seconds)


def run_small_gicp(
    log_path: str | Path,
    max_scans: int | None = None,
    threads: int = DEFAULT_THREADS,
    downsampling_m: float = GICP_DOWNSAMPLING_M,
    max_correspondence_m: float = GICP_MAX_CORRESPONDENCE_M,
) -> PeerRun:
    """small_gicp GICP, each scan registered to the previous one (constant-velocity guess)."""
    import small_gicp

    T = np.eye(4)
    delta = np.eye(4)
    previous = None
    poses, stamps = [], []
    seconds = 0.0
    for scan in iter_scans(log_path, max_scans):
        xyz = np.asarray(scan.xyz, dtype=np.float64)
        t0 = time.perf_counter()
        cloud, tree = small_gicp.preprocess_points(
            xyz,
            downsampling_resolution=downsampling_m,
            num_neighbors=GICP_NUM_NEIGHBORS,
            num_threads=threads,
        )
        if previous is not None:
            result = small_gicp.align(
                previous[0],
                cloud,
                previous[1],
                init_T_target_source=delta,
                registration_type="GICP",
                max_correspondence_distance=max_correspondence_m,
                num_threads=threads,
            )
            delta = np.asarray(result.T_target_source)
            T = T @ delta
        previous = (cloud, tree)
        seconds += time.perf_counter() - t0
        poses.append(T.copy())
        stamps.append(scan.stamp_ns)
    return PeerRun("small_gicp GICP", np.asarray(poses), np.asarray(stamps, np.int64), seconds)


def run_small_gicp_vgicp(
    log_path: str | Path,
    max_scans: int | None = None,
    threads: int = DEFAULT_THREADS,
    downsampling_m: float = VGICP_DOWNSAMPLING_M,
    map_voxel_m: float = VGICP_MAP_VOXEL_M,
    max_correspondence_m: float = VGICP_MAX_CORRESPONDENCE_M,
    deskew: bool = True,
) -> PeerRun:
    """small_gicp VGICP, each scan registered to a Gaussian voxel map of the earlier ones in the
    world frame, then added to it: constant-velocity guess and deskewing (the last step's
    motion), no CNN, no IMU, no robust kernel. Where a result is not finite, fewer than 30 % of
    the scan's points found the map or it lands over 2 m or 5 deg from the guess, the scan keeps
    the guess (extra `lost` counts them): cnnslam's rejection rules (config `registration`).
    The run also keeps, per scan, the weakest over the strongest eigenvalue of the
    registration's translation information (extra `translation_information_ratio`): near 0
    where the geometry holds a direction free (a tunnel's axis)."""
    import small_gicp

    from cnnslam.mapping import deskew as deskew_points

    voxelmap = small_gicp.GaussianVoxelMap(map_voxel_m)
    voxelmap.set_lru(horizon=VGICP_MAP_HORIZON, clear_cycle=10)
    T, delta = np.eye(4), np.eye(4)
    poses, stamps, ratios = [], [], []
    seconds, previous_ns, lost = 0.0, None, 0
    for scan in iter_scans(log_path, max_scans):
        xyz = np.asarray(scan.xyz, dtype=np.float64)
        times = _point_times(scan, len(xyz))
        t0 = time.perf_counter()
        if deskew and len(times) and previous_ns is not None:
            period_s = max((scan.stamp_ns - previous_ns) * 1e-9, 1e-3)
            xyz = deskew_points(xyz, times, delta, scan_period_s=period_s)
        cloud, _ = small_gicp.preprocess_points(
            xyz,
            downsampling_resolution=downsampling_m,
            num_neighbors=GICP_NUM_NEIGHBORS,
            num_threads=threads,
        )
        if previous_ns is not None:
            guess = T @ delta
            result = small_gicp.align(
                voxelmap,
                cloud,
                guess,
                max_correspondence_distance=max_correspondence_m,
                num_threads=threads,
            )
            # rigid(): small_gicp returns the guess's rotation times its update, so a rotation a
            # little off SO(3) would grow without bound through delta = inv_pose(T) @ T_new.
            T_new = rigid(np.array(result.T_target_source))
            if _plausible(T_new, guess, result.num_inliers / max(cloud.size(), 1)):
                ratios.append(translation_information_ratio(np.array(result.H)))
            else:
                T_new, lost = guess, lost + 1  # lost the map: coast on constant velocity
            delta = inv_pose(T) @ T_new
            T = T_new
        voxelmap.insert(cloud, T)
        seconds += time.perf_counter() - t0
        poses.append(T.copy())
        stamps.append(scan.stamp_ns)
        previous_ns = scan.stamp_ns
    return PeerRun(
        "small_gicp VGICP scan-to-map",
        np.asarray(poses),
        np.asarray(stamps, np.int64),
        seconds,
        {"translation_information_ratio": np.asarray(ratios), "lost": lost},
    )


def _plausible(T: np.ndarray, guess: np.ndarray, inlier_fraction: float) -> bool:
    """A registration result worth keeping: finite, most points matched, near the guess (every
    comparison written so that a NaN fails it)."""
    if not np.all(np.isfinite(T)):
        return False
    jump = inv_pose(guess) @ T
    return bool(
        inlier_fraction >= 0.3
        and np.linalg.norm(jump[:3, 3]) <= VGICP_MAX_JUMP_M
        and rotation_angle(jump[:3, :3]) <= np.radians(VGICP_MAX_JUMP_DEG)
    )


def translation_information_ratio(H: np.ndarray) -> float:
    """The weakest over the strongest eigenvalue of the translation block of a 6 x 6
    registration Hessian (small_gicp's order: rotation, then translation); 0 where a direction
    carries no information at all."""
    block = 0.5 * (H[3:, 3:] + H[3:, 3:].T)
    if not np.all(np.isfinite(block)):
        return 0.0
    w = np.linalg.eigvalsh(block)
    return float(max(w[0], 0.0) / w[-1]) if w[-1] > 0 else 0.0


PEERS = {
    "kiss-icp": run_kiss_icp,
    "genz-icp": run_genz_icp,
    "small-gicp": run_small_gicp,
    "small-gicp-vgicp": run_small_gicp_vgicp,
    "kiss-slam": run_kiss_slam,
}
