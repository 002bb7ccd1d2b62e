# SPDX-License-Identifier: MIT
import numpy as np
import pytest

from cnnslam import geometry as g


def test_quaternion_round_trip_and_known_value():
    R = g.rpy_to_matrix(0.1, -0.2, 2.5)
    assert np.allclose(g.quat_to_matrix(g.matrix_to_quat(R)), R)
    # 90 deg about z: q = (0, 0, sin 45, cos 45)
    assert np.allclose(g.matrix_to_quat(g.rot_z(np.pi / 2)), [0, 0, np.sqrt(0.5), np.sqrt(0.5)])


@pytest.mark.parametrize("angle", [0.0, 1e-9, 0.3, np.pi - 1e-6, np.pi])
def test_so3_exp_log_inverse(angle):
    axis = np.array([1.0, -2.0, 0.5]) / np.linalg.norm([1.0, -2.0, 0.5])
    R = g.so3_exp(angle * axis)
    assert np.isclose(g.rotation_angle(R), angle, atol=1e-6)
    assert np.allclose(g.so3_exp(g.so3_log(R)), R, atol=1e-6)


def test_rpy_round_trip():
    rpy = np.array([0.05, -0.3, 1.2])
    assert np.allclose(g.matrix_to_rpy(g.rpy_to_matrix(*rpy)), rpy)


def test_inverse_and_relative():
    A = g.make_pose(g.rpy_to_matrix(0.1, 0.2, 0.3), [1.0, 2.0, 3.0])
    B = g.make_pose(g.rot_z(0.5), [-1.0, 0.0, 4.0])
    assert np.allclose(g.inv_pose(A) @ A, np.eye(4))
    assert np.allclose(A @ g.relative(A, B), B)
    assert np.allclose(g.inv_pose(np.stack([A, B]))[1], np.linalg.inv(B))


def test_interpolate_poses_midpoint_and_clamp():
    T0 = np.eye(4)
    T1 = g.make_pose(g.rot_z(0.4), [2.0, 0.0, 0.0])
    stamps = np.array([100, 200], dtype=np.int64)
    out = g.interpolate_poses(stamps, np.stack([T0, T1]), np.array([50, 150, 250]))
    assert np.allclose(out[0], T0) and np.allclose(out[2], T1)
    assert np.allclose(out[1][:3, 3], [1.0, 0, 0])
    assert np.isclose(g.rotation_angle(out[1][:3, :3]), 0.2)
