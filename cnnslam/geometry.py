# SPDX-License-Identifier: MIT
"""Rigid-body helpers on 4x4 float64 poses and 3x3 rotations (numpy only)."""

from __future__ import annotations

import numpy as np


def make_pose(R: np.ndarray | None = None, t: np.ndarray | None = None) -> np.ndarray:
    """A 4x4 homogeneous transform from a rotation and a translation."""
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    if t is not None:
        T[:3, 3] = t
    return T


def inv_pose(T: np.ndarray) -> np.ndarray:
    """Inverse of one (4, 4) or many (K, 4, 4) rigid transforms."""
    R = T[..., :3, :3]
    t = T[..., :3, 3]
    Ti = np.zeros_like(T)
    Rt = np.swapaxes(R, -1, -2)
    Ti[..., :3, :3] = Rt
    Ti[..., :3, 3] = -np.einsum("...ij,...j->...i", Rt, t)
    Ti[..., 3, 3] = 1.0
    return Ti


def rigid(T: np.ndarray) -> np.ndarray:
    """T with its rotation block projected onto SO(3): products of poses from other libraries
    and first-order updates drift off it, and inv_pose (a transpose) would amplify that."""
    U, _, Vt = np.linalg.svd(T[:3, :3])
    R = U @ Vt
    if np.linalg.det(R) < 0:
        R = U @ np.diag([1.0, 1.0, -1.0]) @ Vt
    return make_pose(R, T[:3, 3])


def relative(Ta: np.ndarray, Tb: np.ndarray) -> np.ndarray:
    """Motion of b in the frame of a: inv(Ta) @ Tb."""
    return inv_pose(Ta) @ Tb


def step_motions(T: np.ndarray) -> np.ndarray:
    """(F, 4, 4) poses -> the motion of each in the frame of the one before; [0] is identity."""
    return np.concatenate([np.eye(4)[None], inv_pose(T[:-1]) @ T[1:]])


def transform_points(T: np.ndarray, xyz: np.ndarray) -> np.ndarray:
    """Points (N, 3) moved by T (4, 4)."""
    return xyz @ T[:3, :3].T + T[:3, 3]


def skew(v: np.ndarray) -> np.ndarray:
    """The cross-product matrix [v]x."""
    x, y, z = v
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def so3_exp(w: np.ndarray) -> np.ndarray:
    """Rodrigues: rotation vector (rad) -> rotation matrix; (3,) or (K, 3)."""
    w = np.asarray(w, dtype=np.float64)
    if w.ndim == 2:
        return np.stack([so3_exp(v) for v in w])
    theta = np.linalg.norm(w)
    K = skew(w)
    if theta < 1e-8:
        return np.eye(3) + K + 0.5 * K @ K
    return np.eye(3) + np.sin(theta) / theta * K + (1 - np.cos(theta)) / theta**2 * K @ K


def so3_log(R: np.ndarray) -> np.ndarray:
    """Rotation matrix -> rotation vector (rad), robust near 0 and pi."""
    cos = np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0)
    theta = np.arccos(cos)
    v = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if theta < 1e-6:
        return 0.5 * v
    if np.pi - theta < 1e-4:
        # Near pi the antisymmetric part vanishes: read the axis from the symmetric part.
        B = (R + np.eye(3)) / 2.0
        axis = np.sqrt(np.clip(np.diag(B), 0.0, None))
        i = int(np.argmax(axis))
        axis = B[i] / axis[i]
        axis /= np.linalg.norm(axis)
        if np.dot(axis, v) < 0:
            axis = -axis
        return theta * axis
    return theta / (2.0 * np.sin(theta)) * v


def rotation_angle(R: np.ndarray) -> float:
    """Angle (rad) of a rotation matrix."""
    return float(np.arccos(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0)))


def rot_x(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0, 0], [0, c, -s], [0, s, c]])


def rot_y(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1.0, 0], [-s, 0, c]])


def rot_z(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def rpy_to_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Rz(yaw) Ry(pitch) Rx(roll), the ROS / KITTI OXTS convention."""
    return rot_z(yaw) @ rot_y(pitch) @ rot_x(roll)


def matrix_to_rpy(R: np.ndarray) -> np.ndarray:
    """Inverse of rpy_to_matrix: (roll, pitch, yaw) in rad."""
    pitch = np.arcsin(np.clip(-R[2, 0], -1.0, 1.0))
    roll = np.arctan2(R[2, 1], R[2, 2])
    yaw = np.arctan2(R[1, 0], R[0, 0])
    return np.array([roll, pitch, yaw])


def quat_to_matrix(q: np.ndarray) -> np.ndarray:
    """Quaternion (x, y, z, w), ROS order, -> rotation matrix; (4,) or (K, 4)."""
    q = np.asarray(q, dtype=np.float64)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    x, y, z, w = np.moveaxis(q, -1, 0)
    R = np.empty(q.shape[:-1] + (3, 3))
    R[..., 0, 0] = 1 - 2 * (y * y + z * z)
    R[..., 0, 1] = 2 * (x * y - z * w)
    R[..., 0, 2] = 2 * (x * z + y * w)
    R[..., 1, 0] = 2 * (x * y + z * w)
    R[..., 1, 1] = 1 - 2 * (x * x + z * z)
    R[..., 1, 2] = 2 * (y * z - x * w)
    R[..., 2, 0] = 2 * (x * z - y * w)
    R[..., 2, 1] = 2 * (y * z + x * w)
    R[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return R


def matrix_to_quat(R: np.ndarray) -> np.ndarray:
    """Rotation matrix -> quaternion (x, y, z, w) with w >= 0; (3, 3) or (K, 3, 3)."""
    R = np.asarray(R, dtype=np.float64)
    if R.ndim == 3:
        return np.stack([matrix_to_quat(r) for r in R])
    tr = np.trace(R)
    if tr > 0:
        s = np.sqrt(tr + 1.0) * 2
        q = np.array(
            [(R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, s / 4]
        )
    elif R[0, 0] > R[1, 1] and R[0, 0] > R[2, 2]:
        s = np.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2]) * 2
        q = np.array(
            [s / 4, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s, (R[2, 1] - R[1, 2]) / s]
        )
    elif R[1, 1] > R[2, 2]:
        s = np.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2]) * 2
        q = np.array(
            [(R[0, 1] + R[1, 0]) / s, s / 4, (R[1, 2] + R[2, 1]) / s, (R[0, 2] - R[2, 0]) / s]
        )
    else:
        s = np.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1]) * 2
        q = np.array(
            [(R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, s / 4, (R[1, 0] - R[0, 1]) / s]
        )
    q /= np.linalg.norm(q)
    return q if q[3] >= 0 else -q


def slerp_rotation(R0: np.ndarray, R1: np.ndarray, a: float) -> np.ndarray:
    """Rotation a of the way from R0 to R1 (a in 0..1)."""
    return R0 @ so3_exp(a * so3_log(R0.T @ R1))


def interpolate_pose(T0: np.ndarray, T1: np.ndarray, a: float) -> np.ndarray:
    """Pose a of the way from T0 to T1: slerp in rotation, linear in translation."""
    return make_pose(slerp_rotation(T0[:3, :3], T1[:3, :3], a), (1 - a) * T0[:3, 3] + a * T1[:3, 3])


def interpolate_poses(stamps_ns: np.ndarray, T: np.ndarray, query_ns: np.ndarray) -> np.ndarray:
    """Poses at query stamps, interpolated between the bracketing reference poses.

    Queries outside the reference span take the nearest end pose.
    """
    stamps_ns = np.asarray(stamps_ns, dtype=np.int64)
    query_ns = np.asarray(query_ns, dtype=np.int64)
    idx = np.clip(np.searchsorted(stamps_ns, query_ns, side="right"), 1, len(stamps_ns) - 1)
    out = np.empty((len(query_ns), 4, 4))
    for k, (q, i) in enumerate(zip(query_ns, idx, strict=True)):
        if len(stamps_ns) == 1 or q <= stamps_ns[0]:
            out[k] = T[0]
        elif q >= stamps_ns[-1]:
            out[k] = T[-1]
        else:
            a = (q - stamps_ns[i - 1]) / (stamps_ns[i] - stamps_ns[i - 1])
            out[k] = interpolate_pose(T[i - 1], T[i], float(a))
    return out
