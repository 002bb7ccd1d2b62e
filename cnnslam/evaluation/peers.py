# SPDX-License-Identifier: MIT
"""Peer odometry on a log, for the benchmark: KISS-ICP and small_gicp frame-to-frame GICP.

Both peers are benchmark-only dependencies (pyproject extra `bench`), imported inside the
functions that run them, so this module imports without them. Each run reads the scans with
cnnslam's own reader and returns the poses of the LiDAR at the scan stamps in the frame of the
first scan, plus the time spent inside the peer (log reading and decoding excluded), so the
figures compare with `Mapper` on the same scans in the same process.
"""

from __future__ import annotations

import time
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cnnslam.geometry import interpolate_poses, inv_pose, make_pose, step_motions
from cnnslam.io.registry import open_log

DEFAULT_THREADS = 2

# small_gicp settings: the library defaults of its Python `align` (GICP, 0.25 m voxels, 1 m
# correspondences), with 10 neighbours for the covariances as in its odometry example.
GICP_DOWNSAMPLING_M = 0.25
GICP_MAX_CORRESPONDENCE_M = 1.0
GICP_NUM_NEIGHBORS = 10


@dataclass
class PeerRun:
    """Poses of one peer on one log and the time it took."""

    name: str
    poses: np.ndarray  # (K, 4, 4): LiDAR at scan k in the frame of scan 0
    stamps_ns: np.ndarray  # (K,) int64
    seconds: float  # inside the peer only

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
    poses, stamps, end_ns = [], [], []
    seconds = 0.0
    for scan in iter_scans(log_path, max_scans):
        xyz = np.asarray(scan.xyz, dtype=np.float64)
        has_time = scan.point_time is not None and len(scan.point_time) == len(xyz)
        # KISS-ICP min/max-normalises the per-point times itself and deskews every scan to its
        # *last* point; with deskew off (or no times) the scan is taken as it is.
        times = np.asarray(scan.point_time, dtype=np.float64) if has_time else np.zeros(0)
        t0 = time.perf_counter()
        odometry.register_frame(xyz, times)
        seconds += time.perf_counter() - t0
        poses.append(odometry.last_pose.copy())
        stamps.append(scan.stamp_ns)
        last_s = float(times.max()) if (deskew and has_time and len(times)) else 0.0
        end_ns.append(scan.stamp_ns + int(round(last_s * 1e9)))
    T = np.asarray(poses)
    stamps_ns = np.asarray(stamps, dtype=np.int64)
    end_ns = np.asarray(end_ns, dtype=np.int64)
    if len(T) > 1 and np.any(end_ns != stamps_ns):
        # Poses hold at each scan's last point: bring them back to the scan stamps (the
        # convention of the ground truth and of cnnslam) by interpolating along the trajectory.
        T = interpolate_poses(end_ns, T, stamps_ns)
        T = inv_pose(T[0]) @ T
    return PeerRun("KISS-ICP", T, stamps_ns, seconds)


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


PEERS = {"kiss-icp": run_kiss_icp, "small-gicp": run_small_gicp}
