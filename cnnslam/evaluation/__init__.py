# SPDX-License-Identifier: MIT
"""Trajectory evaluation: the official KITTI odometry metric, ATE/RPE, plots and reports."""

from cnnslam.evaluation.kitti import (
    KittiResult,
    camera_to_lidar_poses,
    kitti_odometry_error,
    kitti_pooled,
    lidar_to_camera_poses,
)
from cnnslam.evaluation.report import EvalResult, PooledResult, evaluate, evaluate_many
from cnnslam.evaluation.trajectory_errors import (
    AteResult,
    ErrorStats,
    RpeResult,
    ate,
    rpe,
    umeyama_alignment,
)

__all__ = [
    "AteResult",
    "ErrorStats",
    "EvalResult",
    "KittiResult",
    "PooledResult",
    "RpeResult",
    "ate",
    "camera_to_lidar_poses",
    "evaluate",
    "evaluate_many",
    "kitti_odometry_error",
    "kitti_pooled",
    "lidar_to_camera_poses",
    "rpe",
    "umeyama_alignment",
]
