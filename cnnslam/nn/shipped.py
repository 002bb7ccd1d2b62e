# SPDX-License-Identifier: MIT
"""Paths of the models shipped in cnnslam/weights (no torch import: the CLI and tests read them)."""

from pathlib import Path

WEIGHTS_DIR = Path(__file__).resolve().parents[1] / "weights"
TRANSLATION = WEIGHTS_DIR / "cnn_t.pt"  # CNN-t (paper Sec. III-B), every log
REFINER = WEIGHTS_DIR / "cnn_t_refine.pt"  # second pass of CNN-t on the warped older frames
ROTATION = WEIGHTS_DIR / "cnn_r.pt"  # CNN-R, for logs without an IMU
