# SPDX-License-Identifier: MIT
"""The official KITTI odometry metric, as the devkit's evaluate_odometry.cpp computes it."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from cnnslam.errors import TrajectoryError

SEGMENT_LENGTHS_M = (100.0, 200.0, 300.0, 400.0, 500.0, 600.0, 700.0, 800.0)
STEP_FRAMES = 10  # devkit: a first frame every second at 10 Hz
FRAME_PERIOD_S = 0.1  # devkit assumes 10 Hz when it turns frames into speed
SPEED_BINS_M_S = tuple(float(v) for v in range(2, 25, 2))  # devkit: 2, 4, ..., 24 m/s
SPEED_HALF_WIDTH_M_S = 2.0  # devkit: |speed - bin| < 2
MIN_SEGMENTS_PER_BIN = 3  # devkit writes a bin only when num > 2.5

# Columns of KittiResult.segments, in the devkit's `errors` struct order.
SEG_FIRST, SEG_R_ERR, SEG_T_ERR, SEG_LEN, SEG_SPEED = range(5)
RAD_PER_M_TO_DEG_PER_100M = 180.0 / np.pi * 100.0


@dataclass(frozen=True)
class KittiResult:
    """Mean KITTI errors plus the per-segment rows and the devkit's per-length/speed tables."""

    t_err_pct: float  # mean translation error over segments, % of segment length
    r_err_deg_100m: float  # mean rotation error, deg per 100 m
    segments: np.ndarray  # (S, 5): first_frame, r_err rad/m, t_err m/m, length m, speed m/s
    per_length: dict[float, tuple[float, float, int]] = field(default_factory=dict)
    per_speed: dict[float, tuple[float, float, int]] = field(default_factory=dict)

    @property
    def num_segments(self) -> int:
        return int(len(self.segments))

    def to_dict(self) -> dict:
        """JSON-ready summary (NaN becomes None); tables as {key: [t_err %, r_err deg/100m, n]}."""
        return {
            "t_err_pct": _finite_or_none(self.t_err_pct),
            "r_err_deg_100m": _finite_or_none(self.r_err_deg_100m),
            "num_segments": self.num_segments,
            "per_length_m": {f"{k:g}": list(v) for k, v in self.per_length.items()},
            "per_speed_m_s": {f"{k:g}": list(v) for k, v in self.per_speed.items()},
        }


def _finite_or_none(x: float) -> float | None:
    return float(x) if np.isfinite(x) else None


def _as_poses(T: np.ndarray, name: str) -> np.ndarray:
    T = np.asarray(T, dtype=np.float64)
    if T.ndim != 3 or T.shape[1:] != (4, 4):
        raise TrajectoryError(f"{name}: expected poses of shape (K, 4, 4), found {T.shape}")
    return T


def check_pair(gt: np.ndarray, est: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Both trajectories as (K, 4, 4) float64 with one estimated pose per ground-truth pose."""
    gt, est = _as_poses(gt, "ground truth"), _as_poses(est, "estimate")
    if len(gt) != len(est):
        raise TrajectoryError(
            f"estimate has {len(est)} poses, ground truth has {len(gt)}: "
            "one estimated pose per ground-truth frame is needed"
        )
    if len(gt) == 0:
        raise TrajectoryError("the trajectories have no poses")
    return gt, est


def trajectory_distances(T: np.ndarray) -> np.ndarray:
    """Path length (m) travelled up to each frame (devkit trajectoryDistances)."""
    d = T[:-1, :3, 3] - T[1:, :3, 3]
    step = np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] + d[:, 2] * d[:, 2])
    # cumsum adds sequentially, as the devkit's loop does.
    return np.concatenate([[0.0], np.cumsum(step)])


def last_frames(dist: np.ndarray, first: np.ndarray, length_m: float) -> np.ndarray:
    """First frame past dist[first] + length, or -1 (devkit lastFrameFromSegmentLength)."""
    # dist is non-decreasing, so "first i with dist[i] > x" is a right-sided binary search.
    last = np.searchsorted(dist, dist[first] + length_m, side="right")
    return np.where(last < len(dist), last, -1)


def rotation_error(E: np.ndarray) -> np.ndarray:
    """Rotation angle (rad) of pose errors (..., 4, 4), clamped exactly as the devkit does."""
    d = 0.5 * (E[..., 0, 0] + E[..., 1, 1] + E[..., 2, 2] - 1.0)
    return np.arccos(np.maximum(np.minimum(d, 1.0), -1.0))


def translation_error(E: np.ndarray) -> np.ndarray:
    """Translation norm (m) of pose errors (..., 4, 4)."""
    t = E[..., :3, 3]
    return np.sqrt(t[..., 0] * t[..., 0] + t[..., 1] * t[..., 1] + t[..., 2] * t[..., 2])


def sequence_segments(
    gt: np.ndarray,
    est: np.ndarray,
    lengths_m: Sequence[float] = SEGMENT_LENGTHS_M,
    step_frames: int = STEP_FRAMES,
    frame_period_s: float = FRAME_PERIOD_S,
) -> np.ndarray:
    """Per-segment errors (S, 5) in devkit order (calcSequenceErrors), vectorised."""
    gt, est = check_pair(gt, est)
    dist = trajectory_distances(gt)
    first = np.arange(0, len(gt), step_frames)
    lengths = np.asarray(lengths_m, dtype=np.float64)
    # (F, L) table of last frames; flattening row-major keeps the devkit's first-frame-major order.
    last = np.stack([last_frames(dist, first, L) for L in lengths], axis=1)
    f_idx, l_idx = np.nonzero(last >= 0)
    f, lf, L = first[f_idx], last[f_idx, l_idx], lengths[l_idx]
    if len(f) == 0:
        return np.zeros((0, 5))
    # A general inverse, as the devkit's Matrix::inv: result files are not exactly orthonormal.
    inv = np.linalg.inv
    delta_gt = inv(gt[f]) @ gt[lf]
    delta_est = inv(est[f]) @ est[lf]
    E = inv(delta_est) @ delta_gt
    speed = L / (frame_period_s * (lf - f + 1))
    return np.column_stack(
        [f.astype(np.float64), rotation_error(E) / L, translation_error(E) / L, L, speed]
    )


def binned_errors(
    segments: np.ndarray, column: int, centres: Sequence[float], half_width: float
) -> dict[float, tuple[float, float, int]]:
    """Mean (t_err %, r_err deg/100m, count) of segments near each centre (saveErrorPlots)."""
    table = {}
    for c in centres:
        sel = segments[np.abs(segments[:, column] - c) < half_width]
        if len(sel) >= MIN_SEGMENTS_PER_BIN:
            table[float(c)] = (
                float(sel[:, SEG_T_ERR].mean() * 100.0),
                float(sel[:, SEG_R_ERR].mean() * RAD_PER_M_TO_DEG_PER_100M),
                int(len(sel)),
            )
    return table


def result_from_segments(
    segments: np.ndarray, lengths_m: Sequence[float] = SEGMENT_LENGTHS_M
) -> KittiResult:
    """Means and tables of a set of segments (one sequence's, or pooled over sequences)."""
    segments = np.asarray(segments, dtype=np.float64).reshape(-1, 5)
    if len(segments) == 0:  # callers say so: the path is shorter than the shortest length
        t_err, r_err = float("nan"), float("nan")
    else:
        t_err = float(segments[:, SEG_T_ERR].mean() * 100.0)
        r_err = float(segments[:, SEG_R_ERR].mean() * RAD_PER_M_TO_DEG_PER_100M)
    return KittiResult(
        t_err_pct=t_err,
        r_err_deg_100m=r_err,
        segments=segments,
        per_length=binned_errors(segments, SEG_LEN, lengths_m, 1.0),  # devkit: |len - L| < 1
        per_speed=binned_errors(segments, SEG_SPEED, SPEED_BINS_M_S, SPEED_HALF_WIDTH_M_S),
    )


def kitti_odometry_error(
    gt: np.ndarray,
    est: np.ndarray,
    lengths_m: Sequence[float] = SEGMENT_LENGTHS_M,
    step_frames: int = STEP_FRAMES,
    frame_period_s: float = FRAME_PERIOD_S,
) -> KittiResult:
    """KITTI t_err (%) and r_err (deg/100 m) of one sequence, no alignment, camera frame."""
    seg = sequence_segments(gt, est, lengths_m, step_frames, frame_period_s)
    return result_from_segments(seg, lengths_m)


def kitti_pooled(results: Sequence[KittiResult]) -> KittiResult:
    """Overall figure of several sequences: the mean over all their segments, as the devkit's."""
    if not results:
        raise TrajectoryError("no sequence results to pool")
    return result_from_segments(np.concatenate([r.segments for r in results], axis=0))


def _tr44(Tr: np.ndarray) -> np.ndarray:
    Tr = np.asarray(Tr, dtype=np.float64)
    if Tr.shape == (3, 4):
        Tr = np.vstack([Tr, [0.0, 0.0, 0.0, 1.0]])
    if Tr.shape != (4, 4):
        raise TrajectoryError(f"calibration Tr: expected a 3x4 or 4x4 matrix, found {Tr.shape}")
    return Tr


def lidar_to_camera_poses(T_lidar: np.ndarray, Tr: np.ndarray) -> np.ndarray:
    """LiDAR-frame poses to the left-camera frame: Tr @ T @ inv(Tr) (Tr: velodyne -> camera)."""
    Tr = _tr44(Tr)
    return Tr @ np.asarray(T_lidar, dtype=np.float64) @ np.linalg.inv(Tr)


def camera_to_lidar_poses(T_cam: np.ndarray, Tr: np.ndarray) -> np.ndarray:
    """Left-camera-frame poses to the LiDAR frame: inv(Tr) @ T @ Tr."""
    Tr = _tr44(Tr)
    return np.linalg.inv(Tr) @ np.asarray(T_cam, dtype=np.float64) @ Tr
