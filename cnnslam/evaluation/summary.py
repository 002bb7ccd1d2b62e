# SPDX-License-Identifier: MIT
"""The few figures a mapping run prints about itself against the log's ground truth."""

from __future__ import annotations

import numpy as np

from cnnslam.evaluation.kitti import kitti_odometry_error
from cnnslam.evaluation.trajectory_errors import ate, rpe
from cnnslam.geometry import interpolate_poses, inv_pose
from cnnslam.types import GroundTruth


def ground_truth_at(gt: GroundTruth, stamps_ns: np.ndarray) -> np.ndarray:
    """Ground truth at the scan stamps, in the frame of the first scan."""
    T = interpolate_poses(gt.stamp_ns, gt.T, stamps_ns)
    return inv_pose(T[0]) @ T


def quick_evaluation(gt: np.ndarray, est: np.ndarray) -> dict:
    """KITTI t_err / r_err (LiDAR frame), ATE and end drift of a run against its ground truth."""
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
