# SPDX-License-Identifier: MIT
"""cnnslam.evaluation.peers: a peer's translations put on the true rotations, agreement with a
reference where there is no ground truth, pose times of deskewing peers, the registration's
information ratio; lazy peer imports."""

import subprocess
import sys

import numpy as np
import pytest

from cnnslam.evaluation.peers import (
    _plausible,
    at_scan_stamps,
    compose,
    frame_agreement,
    on_true_rotations,
    path_length_m,
    pose_times_ns,
    translation_information_ratio,
)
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
        "assert not {'kiss_icp', 'kiss_slam', 'small_gicp'} & set(sys.modules); "
        "print(sorted(p.PEERS))"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    for name in ("kiss-icp", "genz-icp", "small-gicp", "small-gicp-vgicp", "kiss-slam"):
        assert f"'{name}'" in r.stdout


def test_frame_agreement_reads_a_long_peer_and_a_sideways_one():
    ref = _drive(1.0, 2.0, 30)
    long = frame_agreement(_drive(1.02, 2.0, 30), ref)
    assert np.isclose(long["median_step_pct"], 2.0)
    assert np.isclose(long["median_length_pct"], 2.0)
    assert np.isclose(long["path_ratio"], 1.02)
    assert long["frames"] == 29
    # Every step 0.1 m sideways: the step vectors differ by 10 %, their lengths by 0.5 %.
    steps = [make_pose(np.eye(3), [1.0, 0.1, 0.0])] * 29
    side = frame_agreement(compose([s[:3, 3] for s in steps], [s[:3, :3] for s in steps]),
                           _drive(1.0, 0.0, 30))  # fmt: skip
    assert np.isclose(side["median_step_pct"], 10.0)
    assert np.isclose(side["median_length_pct"], 100 * (np.hypot(1.0, 0.1) - 1.0))
    # A reference standing still gives no figure rather than a division by zero.
    still = frame_agreement(ref, np.repeat(np.eye(4)[None], 30, axis=0))
    assert still["median_step_pct"] is None
    with pytest.raises(ValueError):
        frame_agreement(ref[:10], ref)


def test_pose_times_and_back_to_the_scan_stamps():
    times = np.linspace(-0.05, 0.05, 101)
    assert pose_times_ns(1_000_000_000, times, 1.0) == 1_050_000_000  # KISS-ICP: last point
    assert pose_times_ns(1_000_000_000, times, 0.5) == 1_000_000_000  # GenZ-ICP: the middle
    assert pose_times_ns(7, None, 1.0) == 7 and pose_times_ns(7, np.zeros(0), 0.5) == 7
    # Poses at the end of each 0.1 s sweep of a drive at 10 m/s: back at the stamps, 0.5 m less.
    stamps = np.arange(5, dtype=np.int64) * 100_000_000
    end = stamps + 50_000_000
    T = np.array([make_pose(np.eye(3), [10.0 * t * 1e-9, 0, 0]) for t in end])
    back = at_scan_stamps(T, end, stamps)
    np.testing.assert_allclose(back[:, 0, 3], [0.0, 1.0, 2.0, 3.0, 4.0], atol=1e-9)
    assert at_scan_stamps(T, stamps, stamps) is T


def test_information_ratio_and_plausible_results():
    H = np.diag([1.0, 1.0, 1.0, 400.0, 100.0, 4.0])
    assert np.isclose(translation_information_ratio(H), 0.01)
    assert translation_information_ratio(np.diag([1.0, 1, 1, 5, 5, 0])) == 0.0
    assert translation_information_ratio(np.full((6, 6), np.nan)) == 0.0
    guess = make_pose(np.eye(3), [1.0, 0, 0])
    assert _plausible(make_pose(np.eye(3), [2.5, 0, 0]), guess, 0.9)
    assert not _plausible(make_pose(np.eye(3), [3.5, 0, 0]), guess, 0.9)  # a 2.5 m jump
    assert not _plausible(make_pose(rpy_to_matrix(0, 0, 0.2), [1.0, 0, 0]), guess, 0.9)
    assert not _plausible(guess, guess, 0.1)  # few points matched
    assert not _plausible(np.full((4, 4), np.nan), guess, 0.9)


def test_genz_icp_takes_the_outdoor_preset_with_deskewing():
    pytest.importorskip("genz_icp")
    from cnnslam.evaluation.peers import genz_icp_config

    cfg = genz_icp_config()
    assert cfg.data.deskew is True
    assert cfg.mapping.voxel_size == pytest.approx(0.6)


def test_kiss_slam_without_a_loop_is_kiss_icp(tmp_path):
    """KISS-SLAM is KISS-ICP's odometry cut into 100 m local maps: on a drive shorter than one
    (40 scans, 85 m) with no place to close, its poses are KISS-ICP's to rounding, one per
    scan at the scan stamps, the first the identity."""
    pytest.importorskip("kiss_slam")
    from cnnslam.evaluation.peers import log_ground_truth, run_kiss_icp, run_kiss_slam
    from cnnslam.simulation import simulate_log

    log = tmp_path / "drive.mcap"
    simulate_log(
        log, world="urban", sensor="vlp16", seconds=4.0, seed=5, moving_objects=False,
        drive_style="fast",
    )  # fmt: skip
    slam, icp = run_kiss_slam(log, threads=1), run_kiss_icp(log, threads=1)
    gt = log_ground_truth(log)
    assert 50.0 < path_length_m(gt) < 100.0
    assert slam.scans == icp.scans == len(gt) and slam.extra["closures"] == 0
    np.testing.assert_array_equal(slam.stamps_ns, icp.stamps_ns)
    np.testing.assert_allclose(slam.poses, icp.poses, atol=1e-9)
    np.testing.assert_allclose(slam.poses[0], np.eye(4), atol=1e-9)
