# SPDX-License-Identifier: MIT
"""Absolute and relative trajectory errors (Umeyama-aligned ATE, RPE) as evo computes them."""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from cnnslam.errors import TrajectoryError
from cnnslam.evaluation.kitti import check_pair
from cnnslam.geometry import inv_pose

log = logging.getLogger(__name__)

ALIGNMENTS = ("se3", "sim3", "none")


@dataclass(frozen=True)
class ErrorStats:
    """Summary statistics of a set of errors, the ones evo's APE/RPE print."""

    rmse: float
    mean: float
    median: float
    std: float
    min: float
    max: float

    @classmethod
    def of(cls, e: np.ndarray) -> ErrorStats:
        """Statistics of the errors e (population std, as numpy and evo)."""
        e = np.asarray(e, dtype=np.float64)
        if len(e) == 0:
            nan = float("nan")
            return cls(nan, nan, nan, nan, nan, nan)
        return cls(
            rmse=float(np.sqrt(np.mean(e * e))),
            mean=float(np.mean(e)),
            median=float(np.median(e)),
            std=float(np.std(e)),
            min=float(np.min(e)),
            max=float(np.max(e)),
        )

    def to_dict(self) -> dict:
        return {k: (v if np.isfinite(v) else None) for k, v in self.__dict__.items()}


def umeyama_alignment(
    src: np.ndarray, dst: np.ndarray, with_scale: bool = False
) -> tuple[np.ndarray, np.ndarray, float]:
    """(R, t, s) minimising sum ||dst - (s R src + t)||^2 for points (N, 3) (Umeyama 1991)."""
    src, dst = np.asarray(src, dtype=np.float64), np.asarray(dst, dtype=np.float64)
    if src.shape != dst.shape or src.ndim != 2 or src.shape[1] != 3:
        raise TrajectoryError(
            f"Umeyama: expected two (N, 3) point sets, found {src.shape}, {dst.shape}"
        )
    mu_s, mu_d = src.mean(axis=0), dst.mean(axis=0)
    xs, xd = src - mu_s, dst - mu_d
    var_s = float(np.mean(np.sum(xs * xs, axis=1)))
    cov = xd.T @ xs / len(src)
    U, d, Vt = np.linalg.svd(cov)
    S = np.eye(3)
    if np.linalg.det(U) * np.linalg.det(Vt) < 0:
        S[2, 2] = -1.0  # a reflection is not a rotation: flip the weakest axis
    if np.linalg.matrix_rank(cov) == 0:
        # evo refuses rank < 2; a straight path (rank 1) leaves only a spin about the line free,
        # which changes no error, so only the truly stationary case falls back to no rotation.
        R = np.eye(3)
    else:
        R = U @ S @ Vt
    if with_scale:
        if var_s <= 0.0:
            raise TrajectoryError("Sim(3) alignment: the estimate does not move, no scale")
        s = float(np.sum(d * np.diag(S)) / var_s)
    else:
        s = 1.0
    t = mu_d - s * R @ mu_s
    return R, t, s


def align_trajectory(
    gt: np.ndarray, est: np.ndarray, align: str = "se3"
) -> tuple[np.ndarray, np.ndarray, float]:
    """(est moved onto gt, the 4x4 similarity applied, its scale) for align in se3|sim3|none."""
    if align not in ALIGNMENTS:
        raise TrajectoryError(f"alignment {align!r}: expected one of {', '.join(ALIGNMENTS)}")
    if align == "none":
        return est.copy(), np.eye(4), 1.0
    R, t, s = umeyama_alignment(est[:, :3, 3], gt[:, :3, 3], with_scale=(align == "sim3"))
    out = est.copy()
    out[:, :3, :3] = R @ est[:, :3, :3]
    out[:, :3, 3] = s * est[:, :3, 3] @ R.T + t
    S = np.eye(4)
    S[:3, :3], S[:3, 3] = s * R, t
    return out, S, s


@dataclass(frozen=True)
class AteResult:
    """Absolute trajectory error (m, translation part) after alignment."""

    align: str
    scale: float
    transform: np.ndarray  # (4, 4) similarity applied to the estimate
    errors_m: np.ndarray  # (K,)
    stats: ErrorStats

    def to_dict(self) -> dict:
        return {
            "align": self.align,
            "scale": self.scale,
            "transform": self.transform.tolist(),
            **{f"{k}_m": v for k, v in self.stats.to_dict().items()},
        }


def ate(gt: np.ndarray, est: np.ndarray, align: str = "se3") -> AteResult:
    """ATE: ||t_gt - t_est|| per pose after Umeyama alignment (evo APE, translation part)."""
    gt, est = check_pair(gt, est)
    aligned, S, s = align_trajectory(gt, est, align)
    e = np.linalg.norm(gt[:, :3, 3] - aligned[:, :3, 3], axis=1)
    return AteResult(align=align, scale=s, transform=S, errors_m=e, stats=ErrorStats.of(e))


def rotation_angle_rad(R: np.ndarray) -> np.ndarray:
    """Angle (rad) of rotations (..., 3, 3), accurate near zero (atan2 of sine and cosine parts)."""
    # acos(0.5 (tr - 1)) loses half the digits near 0; evo's quaternion angle does not, nor this.
    v = np.stack(
        [R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]],
        axis=-1,
    )
    tr = R[..., 0, 0] + R[..., 1, 1] + R[..., 2, 2]
    return np.arctan2(0.5 * np.linalg.norm(v, axis=-1), 0.5 * (tr - 1.0))


@dataclass(frozen=True)
class RpeResult:
    """Relative pose error over `delta` frames: translation (m) and rotation (deg) parts."""

    delta: int
    translation_m: ErrorStats
    rotation_deg: ErrorStats

    def to_dict(self) -> dict:
        return {
            "delta_frames": self.delta,
            "translation_m": self.translation_m.to_dict(),
            "rotation_deg": self.rotation_deg.to_dict(),
        }


def rpe(gt: np.ndarray, est: np.ndarray, delta: int = 1) -> RpeResult:
    """RPE per frame pair (i, i+delta): E = inv(inv(G_i) G_j) inv(P_i) P_j (evo RPE)."""
    gt, est = check_pair(gt, est)
    if delta < 1:
        raise TrajectoryError(f"RPE delta: expected >= 1 frame, found {delta}")
    dg = inv_pose(gt[:-delta]) @ gt[delta:]
    de = inv_pose(est[:-delta]) @ est[delta:]
    E = inv_pose(dg) @ de
    et = np.linalg.norm(E[:, :3, 3], axis=1)
    er = np.degrees(rotation_angle_rad(E[:, :3, :3]))
    return RpeResult(delta=delta, translation_m=ErrorStats.of(et), rotation_deg=ErrorStats.of(er))
