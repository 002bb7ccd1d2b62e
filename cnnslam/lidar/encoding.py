# SPDX-License-Identifier: MIT
"""Encoding of a LiDAR sweep into the paper's 2D matrix (Velas et al. 2018, Sec. III-A).

Each cell (row = laser ring, column = polar cone of R degrees) holds three channels: the mean
height of its points divided by H, the log of their mean horizontal depth, and their mean
intensity. Empty cells are filled by linear interpolation between the nearest filled cells of
the same row (wrapping at 360 deg); a ring without any point stays 0.

Conventions. Our frame is REP-103 (x forward, y left, z up). The paper writes points as
(right, down, front): its height p^y is our -z, its depth ||p^x, p^z|| is our hypot(x, y), its
polar cone angle is our azimuth atan2(y, x). We keep height positive up (channel 0 = z / H), the
sign only flips the learned weights. Row r holds ring r (row 0 = lowest beam). Column
c = floor((azimuth_deg + 180) / R) covers azimuth [cR - 180, (c+1)R - 180): column 0 looks
backwards, columns grow counter-clockwise, so a rotation of the points by +a about z is a shift of
the columns by +a/R (np.roll along axis 2).
"""

from __future__ import annotations

import logging
from dataclasses import asdict, dataclass

import numpy as np
import torch

from cnnslam.errors import InputError
from cnnslam.geometry import inv_pose, rot_x, rot_y, rot_z, transform_points
from cnnslam.types import Scan

log = logging.getLogger(__name__)

N_CHANNELS = 3  # height, log depth, intensity


@dataclass(frozen=True)
class EncoderSettings:
    """Everything that fixes the layout of an encoded matrix (stored in checkpoints)."""

    n_rings: int
    resolution_deg: float = 1.0  # R: width of a polar cone
    height_norm_m: float = 3.0  # H
    min_depth_m: float = 1.0  # horizontal depth floor before the log

    @property
    def cols(self) -> int:
        return int(round(360.0 / self.resolution_deg))

    def to_dict(self) -> dict:
        return asdict(self)


class Encoder:
    """Scan -> float32 matrix [3, n_rings, round(360 / R)] (paper Sec. III-A)."""

    def __init__(
        self,
        n_rings: int,
        resolution_deg: float = 1.0,
        height_norm_m: float = 3.0,
        min_depth_m: float = 1.0,
    ) -> None:
        if n_rings < 1 or resolution_deg <= 0 or height_norm_m <= 0 or min_depth_m <= 0:
            raise ValueError(
                f"encoder needs n_rings >= 1 and positive R, H, min depth; got {n_rings}, "
                f"{resolution_deg}, {height_norm_m}, {min_depth_m}"
            )
        self.settings = EncoderSettings(n_rings, resolution_deg, height_norm_m, min_depth_m)

    @classmethod
    def from_settings(cls, settings: EncoderSettings | dict) -> Encoder:
        s = settings if isinstance(settings, dict) else settings.to_dict()
        return cls(**s)

    @property
    def n_rings(self) -> int:
        return self.settings.n_rings

    @property
    def cols(self) -> int:
        return self.settings.cols

    @property
    def shape(self) -> tuple[int, int, int]:
        return (N_CHANNELS, self.n_rings, self.cols)

    def encode_scan(self, scan: Scan) -> np.ndarray:
        """The scan's matrix; its `ring` must be filled (see cnnslam.lidar.rings)."""
        if scan.ring is None:
            raise InputError("scan has no ring indices: fill them before encoding")
        return self.encode(scan.xyz, scan.intensity, scan.ring)

    def encode(self, xyz: np.ndarray, intensity: np.ndarray, ring: np.ndarray) -> np.ndarray:
        """Points (N, 3), intensities (N,), ring indices (N,) -> matrix [3, rings, cols]."""
        s = self.settings
        rows, cols = s.n_rings, s.cols
        xyz = np.asarray(xyz, dtype=np.float32)
        z = xyz[:, 2]
        ring = np.asarray(ring)
        intensity = np.asarray(intensity, dtype=np.float32)
        x, y = np.array(xyz[:, 0]), np.array(xyz[:, 1])  # contiguous, writable copies
        depth = np.sqrt(x * x + y * y)
        # Column floor((azimuth + 180 deg) / R); azimuth +180 deg is the same cone as -180 deg.
        # torch's atan2 is vectorised, numpy's float32 one is not (0.4 against 4.6 ms for 120k
        # points on this CPU; the last bit differs for about 2 points in a million).
        azimuth = torch.atan2(torch.from_numpy(y), torch.from_numpy(x)).numpy()
        col = ((azimuth + np.pi) * (cols / (2 * np.pi))).astype(np.int32)
        col[col >= cols] -= cols
        ok = (ring >= 0) & (ring < rows) & np.isfinite(depth) & np.isfinite(z)
        if not ok.all():
            log.debug("encoder dropped %d points (ring out of range or not finite)", (~ok).sum())
            col, ring, z, depth, intensity = col[ok], ring[ok], z[ok], depth[ok], intensity[ok]
        flat = ring.astype(np.int32) * cols + col
        size = rows * cols
        count = np.bincount(flat, minlength=size)
        filled = count > 0
        inv = np.divide(1.0, count, out=np.zeros(size), where=filled)
        out = np.empty((N_CHANNELS, size), dtype=np.float32)
        out[0] = np.bincount(flat, weights=z, minlength=size) * (inv / s.height_norm_m)
        # float64 also for a scan with no points, for which bincount returns integers.
        weights = np.maximum(depth, s.min_depth_m)
        mean_depth = np.bincount(flat, weights=weights, minlength=size).astype(np.float64)
        mean_depth *= inv
        out[1] = np.log(mean_depth, out=mean_depth, where=filled)
        out[2] = np.bincount(flat, weights=intensity, minlength=size) * inv
        out = out.reshape(N_CHANNELS, rows, cols)
        return fill_rows(out, filled.reshape(rows, cols))

    def warp(self, m: np.ndarray, T: np.ndarray, by_elevation: bool = False) -> np.ndarray:
        """The matrix m [3, rings, cols] seen from another pose: each cell taken as one point
        (the middle bearing of its cone, its mean depth and height, its intensity), moved by T
        (4x4, this frame's points into the new frame) and encoded again. A ring without points
        stays empty. The refining CNN-t reads what is left of the motion from older frames
        warped by an estimate (nn.models.refine_translations).

        Each point keeps its ring, or with by_elevation goes to the ring whose elevation (the
        median over its cells in m) is nearest its new one, as the sensor at the new pose would
        see it; points beyond the outer rings by more than half a ring's spacing are dropped.
        A ground ring seen 1 m nearer then reads as the lower ring it is in the new frame."""
        s = self.settings
        m = np.asarray(m, dtype=np.float32)
        if m.shape != self.shape:
            raise ValueError(f"expected a matrix {self.shape}, got {m.shape}")
        cols = s.cols
        rows = np.nonzero(~(m == 0).all(axis=(0, 2)))[0]
        r = np.repeat(rows, cols)
        c = np.tile(np.arange(cols), len(rows))
        az = (c + 0.5) * (2 * np.pi / cols) - np.pi
        depth = np.exp(m[1][r, c].astype(np.float64))
        p = np.stack([depth * np.cos(az), depth * np.sin(az), m[0][r, c] * s.height_norm_m], 1)
        q = transform_points(np.asarray(T, dtype=np.float64), p)
        intensity = m[2][r, c]
        if by_elevation and len(rows) > 1:
            elev = np.arctan2(p[:, 2], depth).reshape(len(rows), cols)
            table = np.median(elev, axis=1)
            order = np.argsort(table)
            e, ring = table[order], rows[order]
            new = np.arctan2(q[:, 2], np.hypot(q[:, 0], q[:, 1]))
            j = np.clip(np.searchsorted(e, new), 1, len(e) - 1)
            j = np.where(new - e[j - 1] < e[j] - new, j - 1, j)
            half = 0.5 * np.median(np.diff(e))
            ok = (new > e[0] - half) & (new < e[-1] + half)
            q, intensity, r = q[ok], intensity[ok], ring[j[ok]]
        return self.encode(q, intensity, r)


def warp_older(
    encoder: Encoder, frames: np.ndarray, motion: np.ndarray, by_elevation: bool = False
) -> np.ndarray:
    """frames [N+1, 3, rings, cols] (current last) with the older ones warped into the current
    frame by the step motions (N, 4, 4) (motion k: frame n-N+k in the one before)."""
    out = np.array(frames, dtype=np.float32)
    T = np.eye(4)
    for k in range(1, len(motion) + 1):  # the pose of the current frame in frame n-k
        T = motion[-k] @ T
        out[-1 - k] = encoder.warp(frames[-1 - k], inv_pose(T), by_elevation)
    return out


def fill_rows(m: np.ndarray, filled: np.ndarray) -> np.ndarray:
    """Empty cells linearly interpolated from the nearest filled cells of their row, wrapping."""
    rows, cols = filled.shape
    idx = np.broadcast_to(np.arange(cols, dtype=np.int32), (rows, cols))
    has = filled.any(axis=1)
    first = np.argmax(filled, axis=1).astype(np.int32)
    last = (cols - 1 - np.argmax(filled[:, ::-1], axis=1)).astype(np.int32)
    # Previous filled column (wrapping: before the first one comes the last one, minus cols).
    prev = np.maximum.accumulate(np.where(filled, idx, -1), axis=1)
    # Next filled column (after the last one comes the first one, plus cols).
    nxt = np.minimum.accumulate(np.where(filled, idx, 2 * cols)[:, ::-1], axis=1)[:, ::-1]
    r, c = np.nonzero(~filled & has[:, None])
    p, n = prev[r, c], nxt[r, c]
    p = np.where(p < 0, last[r] - cols, p)
    n = np.where(n >= 2 * cols, first[r] + cols, n)
    w = ((c - p) / (n - p)).astype(np.float32)
    flat = m.reshape(m.shape[0], -1)
    base = r * cols
    out = m.copy()
    out.reshape(m.shape[0], -1)[:, base + c] = (
        flat[:, base + p % cols] * (1.0 - w) + flat[:, base + n % cols] * w
    )
    return out


# A motion [t | rotation vector] seen in the mirror (the world reflected in the sensor's x-z
# plane, y -> -y): with M = diag(1, -1, 1), t -> M t and R -> M R M, whose rotation vector is
# -M w (roll and yaw change sign, pitch does not).
MIRROR_SIGN = np.array([1.0, -1.0, 1.0, -1.0, 1.0, -1.0])


def mirror_columns(m: np.ndarray) -> np.ndarray:
    """Matrices [..., cols] of the mirrored world (y -> -y): azimuth a becomes -a and cone c,
    which covers [cR - 180, (c+1)R - 180) deg, becomes cone cols-1-c: the columns reversed."""
    return np.ascontiguousarray(m[..., ::-1])


def scaled_world(m: np.ndarray, scale: float) -> np.ndarray:
    """Matrices [..., 3, rings, cols] of the world scaled by `scale` about the sensor: every
    point keeps its ring and cone, its height and depth grow by the factor, so channel 0 (h / H)
    is multiplied by it and channel 1 (log depth) shifted by its log; the intensity and a ring
    without points (all zero) stay. Exact where the depths stay above the encoder's floor."""
    out = np.array(m, dtype=np.float32)
    empty = (out == 0).all(axis=(-3, -1), keepdims=True)  # [..., 1, rings, 1]
    out[..., 0, :, :] *= np.float32(scale)
    out[..., 1, :, :] += np.float32(np.log(scale))
    return np.where(empty, np.float32(0), out)


def rotated_encodings(
    encoder: Encoder,
    xyz: np.ndarray,
    intensity: np.ndarray,
    ring: np.ndarray,
    axis: str,
    angles_rad: np.ndarray,
) -> np.ndarray:
    """Matrices [K, 3, rings, cols] of the cloud rotated by each angle about x, y or z (Sec. III-C).

    About z (vertical) a rotation by a whole number of cones is a column shift, so the cloud is
    encoded once per distinct sub-cone remainder and shifted. About x or y the rotated cloud is
    re-encoded for every angle (slower); each point keeps its ring index, i.e. the candidate
    shows how the same laser returns would look from the rotated sensor.
    """
    angles_rad = np.asarray(angles_rad, dtype=np.float64)
    xyz = np.asarray(xyz, dtype=np.float64)
    out = np.empty((len(angles_rad),) + encoder.shape, dtype=np.float32)
    if axis == "z":
        step = np.radians(encoder.settings.resolution_deg)
        shifts = np.round(angles_rad / step).astype(np.int64)
        rems = np.round(angles_rad - shifts * step, 9)
        for rem in np.unique(rems):
            base = encoder.encode(xyz @ rot_z(rem).T if rem else xyz, intensity, ring)
            for k in np.nonzero(rems == rem)[0]:
                out[k] = np.roll(base, shifts[k], axis=2)
        return out
    rot = {"x": rot_x, "y": rot_y}.get(axis)
    if rot is None:
        raise ValueError(f"axis must be x, y or z, found {axis!r}")
    for k, a in enumerate(angles_rad):
        out[k] = encoder.encode(xyz @ rot(a).T, intensity, ring)
    return out
