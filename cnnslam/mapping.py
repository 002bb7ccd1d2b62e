# SPDX-License-Identifier: MIT
"""Motion compensation of sweeps and a bounded voxel map of the registered scans."""

from __future__ import annotations

import logging
import os
import tempfile
from pathlib import Path

import numpy as np

from cnnslam.geometry import so3_log

log = logging.getLogger(__name__)

KEY_BITS = 21  # per axis: +-2^20 voxels, 209 km at 0.2 m
KEY_OFFSET = 1 << (KEY_BITS - 1)
KEY_MASK = (1 << KEY_BITS) - 1
MIN_FLUSH_POINTS = 1_000_000  # pending points merged at once, at least


def _rotate_by_vectors(phi: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Rodrigues' formula applied row by row: Exp(phi[k]) p[k]."""
    theta = np.linalg.norm(phi, axis=1, keepdims=True)
    safe = np.where(theta > 1e-12, theta, 1.0)
    k = phi / safe
    cos, sin = np.cos(theta), np.sin(theta)
    kxp = np.cross(k, p)
    kdp = np.sum(k * p, axis=1, keepdims=True)
    return p * cos + kxp * sin + k * kdp * (1.0 - cos)


def deskew(
    xyz: np.ndarray,
    point_time_s: np.ndarray,
    motion: np.ndarray,
    scan_period_s: float = 0.1,
) -> np.ndarray:
    """Points measured during the sweep, expressed in the sensor frame at the scan stamp.

    motion is T_prev_to_curr (4, 4), the relative pose over one scan period, or a body twist
    (6,) of angular (rad/s) then linear (m/s) velocity. Constant velocity: the sensor at time t
    relative to the stamp sits at (Exp(w t), v t), as geometry.interpolate_pose models it.
    """
    motion = np.asarray(motion, dtype=np.float64)
    if motion.shape == (4, 4):
        w = so3_log(motion[:3, :3]) / scan_period_s
        v = motion[:3, 3] / scan_period_s
    elif motion.shape == (6,):
        w, v = motion[:3], motion[3:]
    else:
        raise ValueError(f"motion must be a (4, 4) pose or a (6,) twist, got shape {motion.shape}")
    # Constant angular velocity: every point turns about the same axis k by |w| t, so Rodrigues'
    # formula needs only per-point sines and cosines and two matrix products.
    dtype = np.float64 if np.asarray(xyz).dtype == np.float64 else np.float32
    p = np.asarray(xyz, dtype=dtype)
    t = np.asarray(point_time_s, dtype=dtype)
    theta = float(np.linalg.norm(w))
    out = p + t[:, None] * v.astype(dtype)[None, :]
    if theta > 1e-9:
        k = (w / theta).astype(dtype)
        K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]], dtype)
        a = theta * t
        c, s = np.cos(a), np.sin(a)
        out += p * (c - 1.0)[:, None] + (p @ K.T) * s[:, None]
        out += np.outer((p @ k) * (1.0 - c), k)
    return out.astype(np.asarray(xyz).dtype, copy=False)


def voxel_keys(xyz: np.ndarray, voxel_size_m: float) -> np.ndarray:
    """One int64 per point naming its voxel; points beyond the key range get -1."""
    idx = np.floor(xyz / voxel_size_m).astype(np.int64) + KEY_OFFSET
    ok = np.all((idx >= 0) & (idx <= KEY_MASK), axis=1)
    keys = (idx[:, 0] << (2 * KEY_BITS)) | (idx[:, 1] << KEY_BITS) | idx[:, 2]
    return np.where(ok, keys, -1)


def _run_starts(keys: np.ndarray) -> np.ndarray:
    """True where a key differs from the one before: neighbours along a ring often share a
    voxel, and dropping those repeats first makes the sort that follows much shorter."""
    run = np.ones(len(keys), bool)
    run[1:] = keys[1:] != keys[:-1]
    return run


def first_per_voxel(keys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Sorted distinct valid voxel keys and the index of the first point in each."""
    idx = np.flatnonzero(_run_starts(keys))
    keys, first = np.unique(keys[idx], return_index=True)
    valid = keys >= 0
    return keys[valid], idx[first[valid]]


def thin_scan(
    xyz: np.ndarray,
    intensity: np.ndarray | None,
    voxel_size_m: float,
    min_range_m: float,
    max_range_m: float,
) -> tuple[np.ndarray, np.ndarray]:
    """A sweep range-gated and cut to its first point per voxel, in the sensor frame.

    The map keeps one point per world voxel anyway; thinning each sweep in its own frame first
    makes it some 3x smaller to keep between the odometry and the map passes.
    """
    xyz = np.asarray(xyz, dtype=np.float32)
    keep = thin_indices(xyz, voxel_size_m, min_range_m, max_range_m)
    inten = np.zeros(len(keep), np.float32) if intensity is None else intensity[keep]
    return xyz[keep], np.asarray(inten, np.float32)


def thin_indices(
    xyz: np.ndarray, voxel_size_m: float, min_range_m: float, max_range_m: float
) -> np.ndarray:
    """Indices, in sensor order, of the first point per voxel among the points between
    min_range_m and max_range_m (thin_scan's choice)."""
    xyz = np.asarray(xyz, dtype=np.float32)
    r2 = np.einsum("ij,ij->i", xyz, xyz)
    ok = (r2 >= min_range_m**2) & (r2 <= max_range_m**2)
    off = int(np.ceil(max_range_m / voxel_size_m)) + 1
    bits = (2 * off).bit_length()
    if 3 * bits <= 31:
        # The gated sweep fits 31-bit keys: key and point index share one int64, and a plain
        # sort of those finds the first point of each voxel (3x faster than np.unique's).
        idx = np.floor(xyz * np.float32(1.0 / voxel_size_m)).astype(np.int32) + np.int32(off)
        keys = np.where(ok, (idx[:, 0] << (2 * bits)) | (idx[:, 1] << bits) | idx[:, 2], -1)
        cand = np.flatnonzero(_run_starts(keys) & ok)
        packed = (keys[cand].astype(np.int64) << 32) | cand
        packed.sort()
        return np.sort(packed[_run_starts(packed >> 32)] & 0xFFFFFFFF)  # back in sensor order
    gated = np.flatnonzero(ok)
    _, first_idx = first_per_voxel(voxel_keys(xyz[gated], voxel_size_m))
    return gated[np.sort(first_idx)]


_STORE_DTYPE = np.dtype([("q", "<i2", 3), ("i", "<f2")])  # a kept point: 8 bytes


class ScanStore:
    """Thinned sweeps of the odometry pass, kept in a temporary file for the map pass.

    Coordinates are stored as int16 multiples of a step (5 mm up to 160 m range), intensity as
    float16: 8 bytes a point, so a 4541-scan log needs ~1.3 GB of disk and no memory. The file
    has no name: the OS frees it when the store is closed or the process ends.
    """

    def __init__(self, folder: str | Path, max_range_m: float = 80.0) -> None:
        self.step_m = max(0.005, float(max_range_m) / 32000.0)
        fd, name = tempfile.mkstemp(prefix=".cnnslam-scans-", suffix=".tmp", dir=folder)
        self._file = os.fdopen(fd, "w+b")
        Path(name).unlink()  # reachable through the open file only: gone when it closes
        self._index: list[tuple[int, int, int]] = []  # (scan index, byte offset, points)
        self._offset = 0

    def append(self, k: int, xyz: np.ndarray, intensity: np.ndarray) -> None:
        q = np.round(np.asarray(xyz, np.float64) / self.step_m)
        q = np.clip(q, -32767, 32767).astype("<i2")
        rec = np.empty(len(q), dtype=_STORE_DTYPE)
        rec["q"], rec["i"] = q, np.asarray(intensity, np.float32)
        self._file.write(rec.tobytes())
        self._index.append((k, self._offset, len(q)))
        self._offset += rec.nbytes

    def __len__(self) -> int:
        return len(self._index)

    def __iter__(self):
        """(scan index, xyz (N, 3) float32, intensity (N,) float32) in the order appended."""
        self._file.flush()
        size = _STORE_DTYPE.itemsize
        for k, off, n in self._index:
            rec = np.frombuffer(os.pread(self._file.fileno(), n * size, off), dtype=_STORE_DTYPE)
            yield (
                k,
                rec["q"].astype(np.float32) * np.float32(self.step_m),
                rec["i"].astype(np.float32),
            )

    def close(self) -> None:
        self._file.close()


class VoxelMap:
    """The first point seen in each voxel, in world coordinates, with a hard bound on its size.

    Scans are deduplicated on arrival and queued; the queue is merged into the key-sorted map
    once it holds as many points as a quarter of the map, so adding is O(scan) amortised.
    """

    def __init__(
        self,
        voxel_size_m: float = 0.2,
        max_points: int = 20_000_000,
        min_range_m: float = 2.0,
        max_range_m: float = 80.0,
    ) -> None:
        self.voxel_size_m = voxel_size_m
        self.max_points = max_points
        self.min_range_m = min_range_m
        self.max_range_m = max_range_m
        self._keys = np.empty(0, np.int64)  # sorted
        self._xyz = np.empty((0, 3), np.float32)
        self._intensity = np.empty(0, np.float32)
        self._pending: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
        self._pending_points = 0
        self._full_warned = False

    def add_scan(
        self, xyz_sensor: np.ndarray, intensity: np.ndarray | None, T_world_sensor: np.ndarray
    ) -> None:
        """Range-gate a scan in the sensor frame, move it into the world and queue its voxels."""
        self.add_voxels(*self.voxelise(xyz_sensor, intensity, T_world_sensor))

    def voxelise(
        self, xyz_sensor: np.ndarray, intensity: np.ndarray | None, T_world_sensor: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """A scan range-gated, moved into the world and cut to its first point per voxel: (keys,
        xyz, intensity) for add_voxels. It touches no state of the map, so threads can prepare
        scans side by side (numpy lets go of the GIL in its sorts and products)."""
        xyz_sensor = np.asarray(xyz_sensor, dtype=np.float32)
        r2 = np.einsum("ij,ij->i", xyz_sensor, xyz_sensor)
        keep = (r2 >= self.min_range_m**2) & (r2 <= self.max_range_m**2)
        T = np.asarray(T_world_sensor, np.float64)
        # float32 is exact enough near the origin of the sensor; the world offset is added in
        # float64 so maps far from their origin keep millimetres.
        local = xyz_sensor[keep] @ T[:3, :3].T.astype(np.float32)
        xyz = local.astype(np.float64) + T[:3, 3]
        inten = (
            np.zeros(int(keep.sum()), np.float32)
            if intensity is None
            else np.asarray(intensity, np.float32)[keep]
        )
        keys, first = first_per_voxel(voxel_keys(xyz, self.voxel_size_m))
        return keys, xyz[first].astype(np.float32), inten[first]

    def add_voxels(self, keys: np.ndarray, xyz: np.ndarray, intensity: np.ndarray) -> None:
        """Queue a scan prepared by voxelise(), after the scans added before it."""
        self._pending.append((keys, xyz, intensity))
        self._pending_points += len(keys)
        if self._pending_points >= max(MIN_FLUSH_POINTS, len(self._keys) // 4):
            self._flush()

    def points(self) -> tuple[np.ndarray, np.ndarray]:
        """Map points (M, 3) float32 in the world frame and their intensity (M,) float32."""
        self._flush()
        return self._xyz, self._intensity

    def __len__(self) -> int:
        self._flush()
        return int(self._keys.shape[0])

    def _flush(self) -> None:
        """Merge the queued scans into the sorted map, keeping the first point of each voxel."""
        if not self._pending:
            return
        keys = np.concatenate([p[0] for p in self._pending])
        xyz = np.concatenate([p[1] for p in self._pending])
        inten = np.concatenate([p[2] for p in self._pending])
        self._pending, self._pending_points = [], 0
        # np.unique's first index is the earliest arrival, so "first point wins" holds in time.
        keys, first = np.unique(keys, return_index=True)
        pos = np.searchsorted(self._keys, keys)
        known = np.zeros(len(keys), bool)
        inside = pos < len(self._keys)
        known[inside] = self._keys[pos[inside]] == keys[inside]
        new = ~known
        keys, first, pos = keys[new], first[new], pos[new]
        room = self.max_points - len(self._keys)
        if len(keys) > room:
            if not self._full_warned:
                log.warning(
                    "voxel map is full (%d points): new voxels are skipped", self.max_points
                )
                self._full_warned = True
            # Keep the voxels that arrived first.
            chosen = np.sort(np.argsort(first, kind="stable")[: max(room, 0)])
            keys, first, pos = keys[chosen], first[chosen], pos[chosen]
        if len(keys) == 0:
            return
        self._keys = np.insert(self._keys, pos, keys)
        self._xyz = np.insert(self._xyz, pos, xyz[first], axis=0)
        self._intensity = np.insert(self._intensity, pos, inten[first])


def voxel_map(cfg) -> VoxelMap:
    """The VoxelMap of a MappingConfig."""
    return VoxelMap(
        voxel_size_m=cfg.voxel_size_m,
        max_points=cfg.max_points,
        min_range_m=cfg.min_range_m,
        max_range_m=cfg.max_range_m,
    )
