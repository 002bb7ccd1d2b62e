# SPDX-License-Identifier: MIT
"""Paths of the models shipped in cnnslam/weights (no torch import: the CLI and tests read them)."""

from pathlib import Path

WEIGHTS_DIR = Path(__file__).resolve().parents[1] / "weights"
TRANSLATION = WEIGHTS_DIR / "cnn_t.pt"  # CNN-t (paper Sec. III-B), 64-beam sensors
# The CNN-t of each beam count: the 64-beam one's convolutions with a head of their own, trained
# on simulated drives of such a sensor (recipes/cnn_t16, cnn_t32, cnn_t128)
TRANSLATION_BY_RINGS = {
    16: WEIGHTS_DIR / "cnn_t16.pt",
    32: WEIGHTS_DIR / "cnn_t32.pt",
    64: TRANSLATION,
    128: WEIGHTS_DIR / "cnn_t128.pt",
}
REFINER = WEIGHTS_DIR / "cnn_t_refine.pt"  # second pass of CNN-t on the warped older frames
ROTATION = WEIGHTS_DIR / "cnn_r.pt"  # CNN-R, for logs without an IMU


def translation_for(n_rings: int | None) -> Path:
    """The shipped CNN-t for a sensor of n_rings beams (the 64-beam one for any other count)."""
    return TRANSLATION_BY_RINGS.get(n_rings, TRANSLATION)
