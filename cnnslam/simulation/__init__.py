# SPDX-License-Identifier: MIT
"""Simulated spinning-LiDAR + IMU logs with ground truth, in procedural worlds."""

from cnnslam.simulation.log import simulate_log

__all__ = ["simulate_log"]
