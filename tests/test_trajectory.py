# SPDX-License-Identifier: MIT
import numpy as np
import pytest

from cnnslam.errors import TrajectoryError
from cnnslam.geometry import make_pose, rpy_to_matrix
from cnnslam.io.trajectory import read_kitti_poses, read_tum, write_kitti_poses, write_tum


def _poses(n=5):
    return np.stack(
        [
            make_pose(rpy_to_matrix(0.01 * k, -0.02 * k, 0.3 * k), [k, 0.5 * k, -0.1 * k])
            for k in range(n)
        ]
    )


def test_kitti_round_trip(tmp_path):
    T = _poses()
    write_kitti_poses(tmp_path / "p.txt", T)
    lines = (tmp_path / "p.txt").read_text().splitlines()
    assert len(lines) == 5 and all(len(line.split()) == 12 for line in lines)
    assert np.allclose(read_kitti_poses(tmp_path / "p.txt"), T, atol=1e-8)


def test_tum_round_trip_keeps_nanoseconds(tmp_path):
    T = _poses()
    stamps = np.array([1_600_000_000_000_000_001 + 100_000_000 * k for k in range(5)])
    write_tum(tmp_path / "p.tum", stamps, T)
    first = (tmp_path / "p.tum").read_text().split()[0]
    assert first == "1600000000.000000001"
    t, T2 = read_tum(tmp_path / "p.tum")
    assert np.allclose(T2, T, atol=1e-8)
    assert np.allclose(t - t[0], 0.1 * np.arange(5))


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("1 2 3\n", "expected 12 numbers"),
        ("", "no poses"),
        ("1 0 0 0 0 1 0 0 0 0 1 x\n", "not a number"),
    ],
)
def test_bad_kitti_files_rejected(tmp_path, text, fragment):
    path = tmp_path / "bad.txt"
    path.write_text(text)
    with pytest.raises(TrajectoryError, match=fragment):
        read_kitti_poses(path)


def test_real_kitti_ground_truth_reads(tmp_path):
    from pathlib import Path

    path = Path(__file__).resolve().parents[1].parent / "shared/data/kitti_odometry/poses/00.txt"
    if not path.is_file():
        pytest.skip("shared KITTI data not present")
    T = read_kitti_poses(path)
    assert T.shape == (4541, 4, 4)
    assert np.allclose(T[0], np.eye(4), atol=1e-6)
