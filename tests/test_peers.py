# SPDX-License-Identifier: MIT
"""cnnslam.evaluation.peers: a peer's translations put on the true rotations; lazy peer imports."""

import subprocess
import sys

import numpy as np

from cnnslam.evaluation.peers import compose, on_true_rotations, path_length_m
from cnnslam.geometry import make_pose, rpy_to_matrix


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


def test_compose_and_path_length_invert_each_other():
    gt = _drive(0.5, 3.0, 20)
    steps = [np.linalg.inv(a) @ b for a, b in zip(gt[:-1], gt[1:], strict=True)]
    T = compose([s[:3, 3] for s in steps], [s[:3, :3] for s in steps])
    np.testing.assert_allclose(T, gt, atol=1e-12)
    assert np.isclose(path_length_m(gt), 0.5 * 19)


def test_the_peers_module_imports_without_the_peers():
    # kiss_icp and small_gicp are benchmark extras: importing the runners must not need them.
    code = (
        "import sys, cnnslam.evaluation.peers as p; "
        "assert 'kiss_icp' not in sys.modules and 'small_gicp' not in sys.modules; "
        "print(sorted(p.PEERS))"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert "kiss-icp" in r.stdout and "small-gicp" in r.stdout
