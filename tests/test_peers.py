# SPDX-License-Identifier: MIT
"""tools/peers.py --gt-rotation: a peer's translations put on the true rotations."""

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))

from peers import on_true_rotations  # noqa: E402

from cnnslam.geometry import make_pose, rpy_to_matrix  # noqa: E402


def _drive(step_m: float, yaw_deg: float, n: int) -> np.ndarray:
    """Poses of n scans, each step_m forward then a turn of yaw_deg."""
    T = [np.eye(4)]
    for _ in range(n - 1):
        T.append(T[-1] @ make_pose(rpy_to_matrix(0.0, 0.0, np.radians(yaw_deg)), [step_m, 0, 0]))
    return np.asarray(T)


def test_a_peer_read_long_keeps_its_scale_and_takes_the_true_turns():
    gt = _drive(1.0, 2.0, 30)
    # The peer: steps 10 % long and no turning at all.
    T, ratio = on_true_rotations(gt, _drive(1.1, 0.0, 30))
    assert np.isclose(ratio, 1.1)
    # Its path is the true one with every step 1.1 m: the true arc scaled by 1.1.
    np.testing.assert_allclose(T[:, :3, :3], gt[:, :3, :3], atol=1e-12)
    np.testing.assert_allclose(T[:, :3, 3], 1.1 * gt[:, :3, 3], atol=1e-9)
    # A perfect peer gives the ground truth back.
    T, ratio = on_true_rotations(gt, gt)
    assert np.isclose(ratio, 1.0)
    np.testing.assert_allclose(T, gt, atol=1e-9)
