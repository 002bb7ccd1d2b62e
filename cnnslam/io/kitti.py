# SPDX-License-Identifier: MIT
"""KITTI odometry sequences and raw drives: Velodyne scans, OXTS IMU and ground truth."""

from __future__ import annotations

import calendar
import logging
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from cnnslam.errors import KittiError, TrajectoryError
from cnnslam.geometry import inv_pose, rpy_to_matrix
from cnnslam.io.trajectory import read_kitti_poses
from cnnslam.lidar.rings import kitti_rings_from_order
from cnnslam.types import GroundTruth, ImuSamples, Scan

log = logging.getLogger(__name__)

EARTH_RADIUS_M = 6378137.0  # WGS84 equatorial radius, as the KITTI devkit uses
# Column indices of an OXTS line (KITTI raw devkit, dataformat.txt).
OXTS_LAT, OXTS_LON, OXTS_ALT, OXTS_ROLL, OXTS_PITCH, OXTS_YAW = range(6)
OXTS_ACCEL = slice(11, 14)  # ax, ay, az: m/s^2 in the OXTS (IMU) frame
OXTS_GYRO = slice(17, 20)  # wx, wy, wz: rad/s in the OXTS (IMU) frame
OXTS_COLUMNS = 30


def read_velodyne_bin(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """(xyz (N, 3) float32 metres, reflectance (N,) float32 0..1) of a KITTI .bin scan."""
    path = Path(path)
    try:
        raw = np.fromfile(path, dtype="<f4")
    except OSError as e:
        raise KittiError(f"{path}: cannot read ({e.strerror})") from None
    size = raw.size * 4
    if size != path.stat().st_size or size % 16:
        raise KittiError(
            f"{path}: {path.stat().st_size} bytes, expected a multiple of 16 "
            "(float32 x, y, z, reflectance per point)"
        )
    points = raw.reshape(-1, 4)
    return np.ascontiguousarray(points[:, :3]), np.ascontiguousarray(points[:, 3])


def _pose34(values: list[float], where: str) -> np.ndarray:
    if len(values) != 12:
        raise KittiError(f"{where}: expected 12 numbers (3x4 row-major), found {len(values)}")
    T = np.eye(4)
    T[:3, :4] = np.reshape(values, (3, 4))
    return T


def _key_values(path: Path) -> dict[str, list[float]]:
    """'KEY: numbers' lines of a KITTI calibration file (non-numeric values skipped)."""
    if not path.is_file():
        raise KittiError(f"{path}: calibration file not found")
    out: dict[str, list[float]] = {}
    for line in path.read_text().splitlines():
        key, sep, rest = line.partition(":")
        if not sep:
            continue
        try:
            out[key.strip()] = [float(v) for v in rest.split()]
        except ValueError:
            continue  # e.g. calib_time: 15-Mar-2012 11:37:16
    return out


def read_calib(path: str | Path) -> dict[str, np.ndarray]:
    """An odometry calib.txt: 'Tr' (4, 4) velodyne -> left camera, 'P0'..'P3' (3, 4)."""
    path = Path(path)
    kv = _key_values(path)
    if "Tr" not in kv:
        raise KittiError(f"{path}: no 'Tr:' line (velodyne -> camera), found {', '.join(kv)}")
    calib = {"Tr": _pose34(kv["Tr"], f"{path}: Tr")}
    for key in ("P0", "P1", "P2", "P3"):
        if key in kv:
            calib[key] = _pose34(kv[key], f"{path}: {key}")[:3]
    return calib


def read_rigid_calib(path: str | Path) -> np.ndarray:
    """A raw-drive calib_*_to_*.txt (R: 9 numbers, T: 3 numbers) as a 4x4 transform."""
    path = Path(path)
    kv = _key_values(path)
    if len(kv.get("R", [])) != 9 or len(kv.get("T", [])) != 3:
        raise KittiError(f"{path}: expected 'R:' with 9 numbers and 'T:' with 3")
    T = np.eye(4)
    T[:3, :3] = np.reshape(kv["R"], (3, 3))
    T[:3, 3] = kv["T"]
    return T


def cam_to_lidar(T_cam: np.ndarray, Tr: np.ndarray) -> np.ndarray:
    """Camera-frame poses (K, 4, 4) -> LiDAR-frame poses: inv(Tr) @ T_cam @ Tr."""
    # A full inverse: the published Tr is rigid only to its 10 printed digits.
    return np.linalg.inv(Tr) @ np.asarray(T_cam) @ Tr


def lidar_to_cam(T_lidar: np.ndarray, Tr: np.ndarray) -> np.ndarray:
    """LiDAR-frame poses (K, 4, 4) -> camera-frame poses: Tr @ T_lidar @ inv(Tr)."""
    return Tr @ np.asarray(T_lidar) @ np.linalg.inv(Tr)


def _indexed_bins(folder: Path, n_stamps: int, stamps_file: Path) -> tuple[list[int], list[Path]]:
    """Frame indices and paths of the .bin scans present (a partial download has fewer)."""
    bins = sorted(folder.glob("*.bin"))
    try:
        indices = [int(p.stem) for p in bins]
    except ValueError:
        raise KittiError(f"{folder}: scan names must be frame numbers (000000.bin)") from None
    if indices and indices[-1] >= n_stamps:
        raise KittiError(
            f"{folder}: scan {bins[-1].name} has no stamp; {stamps_file} has {n_stamps} lines"
        )
    if len(bins) < n_stamps:
        log.info("%s: %d of %d scans present (partial download)", folder, len(bins), n_stamps)
    return indices, bins


def _scan(path: Path, stamp_ns: int) -> Scan:
    xyz, intensity = read_velodyne_bin(path)
    return Scan(stamp_ns, xyz, intensity, ring=kitti_rings_from_order(xyz), frame_id="velodyne")


class _KittiScans:
    """The .bin scans present in a KITTI folder; subclasses set frame_indices, _bins, stamps_ns."""

    frame_indices: list[int]
    _bins: list[Path]
    stamps_ns: np.ndarray

    @property
    def num_scans(self) -> int:
        return len(self._bins)

    @property
    def scan_paths(self) -> list[Path]:
        """The .bin files present, in frame order."""
        return list(self._bins)

    def __len__(self) -> int:
        return len(self._bins)

    def __iter__(self) -> Iterator[Scan]:
        for k, p in zip(self.frame_indices, self._bins, strict=True):
            yield _scan(p, int(self.stamps_ns[k]))


class KittiOdometryReader(_KittiScans):
    """A KITTI odometry sequence folder (velodyne/*.bin, times.txt, calib.txt)."""

    def __init__(self, seq_dir: str | Path, poses_path: str | Path | None = None):
        self.path = Path(seq_dir)
        times = self.path / "times.txt"
        if not times.is_file() or not (self.path / "velodyne").is_dir():
            raise KittiError(f"{self.path}: expected velodyne/ and times.txt (KITTI odometry)")
        try:
            seconds = np.atleast_1d(np.loadtxt(times, dtype=np.float64))
        except ValueError as e:
            raise KittiError(f"{times}: expected one time in seconds per line ({e})") from None
        self.stamps_ns = np.round(seconds * 1e9).astype(np.int64)
        self.frame_indices, self._bins = _indexed_bins(self.path / "velodyne", len(seconds), times)
        default = self.path.parent.parent / "poses" / f"{self.path.name}.txt"
        self.poses_path = (
            Path(poses_path) if poses_path else (default if default.is_file() else None)
        )

    def imu(self) -> ImuSamples | None:
        """KITTI odometry has no IMU."""
        return None

    def calib(self) -> dict[str, np.ndarray]:
        return read_calib(self.path / "calib.txt")

    def ground_truth(self) -> GroundTruth | None:
        """Poses of the scans present, in the LiDAR frame (inv(Tr) T_cam Tr), or None."""
        if self.poses_path is None:
            return None
        try:
            T_cam = read_kitti_poses(self.poses_path)
        except TrajectoryError as e:
            raise KittiError(str(e)) from None
        if len(T_cam) != len(self.stamps_ns):
            raise KittiError(
                f"{self.poses_path}: {len(T_cam)} poses, expected one per line of times.txt "
                f"({len(self.stamps_ns)})"
            )
        idx = np.asarray(self.frame_indices, dtype=np.int64)
        return GroundTruth(self.stamps_ns[idx], cam_to_lidar(T_cam[idx], self.calib()["Tr"]))


def parse_raw_stamp(text: str, where: str = "timestamps.txt") -> int:
    """'2011-09-26 13:02:25.964389445' (UTC) -> int64 ns since the epoch."""
    text = text.strip()
    date, _, frac = text.partition(".")
    try:
        seconds = calendar.timegm(time.strptime(date, "%Y-%m-%d %H:%M:%S"))
        ns = int((frac + "000000000")[:9]) if frac else 0
    except ValueError:
        raise KittiError(
            f"{where}: stamp {text!r}, expected 'YYYY-MM-DD HH:MM:SS.fffffffff'"
        ) from None
    return seconds * 1_000_000_000 + ns


def _read_raw_stamps(path: Path) -> np.ndarray:
    if not path.is_file():
        raise KittiError(f"{path}: timestamps file not found")
    lines = [s for s in path.read_text().splitlines() if s.strip()]
    return np.array(
        [parse_raw_stamp(s, f"{path}:{n + 1}") for n, s in enumerate(lines)], dtype=np.int64
    )


def oxts_to_poses(oxts: np.ndarray) -> np.ndarray:
    """OXTS poses (K, 4, 4) relative to the first, as the devkit's convertOxtsToPose."""
    lat, lon, alt = oxts[:, OXTS_LAT], oxts[:, OXTS_LON], oxts[:, OXTS_ALT]
    scale = np.cos(np.radians(lat[0]))  # Mercator scale from the first latitude
    T = np.tile(np.eye(4), (len(oxts), 1, 1))
    T[:, 0, 3] = scale * np.radians(lon) * EARTH_RADIUS_M
    T[:, 1, 3] = scale * EARTH_RADIUS_M * np.log(np.tan(np.radians(90.0 + lat) / 2.0))
    T[:, 2, 3] = alt
    for k, row in enumerate(oxts):
        T[k, :3, :3] = rpy_to_matrix(row[OXTS_ROLL], row[OXTS_PITCH], row[OXTS_YAW])
    return inv_pose(T[0]) @ T


class KittiRawReader(_KittiScans):
    """A KITTI raw drive folder (velodyne_points/, oxts/); calib in the parent date folder."""

    def __init__(self, drive_dir: str | Path):
        self.path = Path(drive_dir)
        velo = self.path / "velodyne_points"
        if not (velo / "data").is_dir():
            raise KittiError(f"{self.path}: expected velodyne_points/data (KITTI raw drive)")
        self.stamps_ns = _read_raw_stamps(velo / "timestamps.txt")
        self.frame_indices, self._bins = _indexed_bins(
            velo / "data", len(self.stamps_ns), velo / "timestamps.txt"
        )
        calib = next(
            (
                d / "calib_imu_to_velo.txt"
                for d in (self.path.parent, self.path)
                if (d / "calib_imu_to_velo.txt").is_file()
            ),
            None,
        )
        # T_velo_imu maps IMU coordinates into the Velodyne frame.
        self.T_lidar_imu = read_rigid_calib(calib) if calib else None
        self._oxts: tuple[np.ndarray, np.ndarray] | None = None

    def _read_oxts(self) -> tuple[np.ndarray, np.ndarray] | None:
        """(stamps_ns (M,), OXTS rows (M, 30)) or None when the drive has no oxts/."""
        if self._oxts is None:
            folder = self.path / "oxts"
            if not (folder / "data").is_dir():
                return None
            stamps = _read_raw_stamps(folder / "timestamps.txt")
            files = sorted((folder / "data").glob("*.txt"))
            rows, keep = [], []
            for p in files:
                values = p.read_text().split()
                if len(values) < OXTS_COLUMNS - 5:  # older drives lack the last status fields
                    raise KittiError(f"{p}: {len(values)} numbers, expected {OXTS_COLUMNS}")
                k = int(p.stem)
                if k >= len(stamps):
                    raise KittiError(f"{p}: no stamp; {folder}/timestamps.txt has {len(stamps)}")
                rows.append([float(v) for v in values[: OXTS_COLUMNS - 5]])
                keep.append(k)
            if not rows:
                return None
            self._oxts = (stamps[keep], np.array(rows, dtype=np.float64))
        return self._oxts

    def imu(self) -> ImuSamples | None:
        """OXTS angular rates and accelerations (OXTS frame), or None without oxts/."""
        oxts = self._read_oxts()
        if oxts is None:
            return None
        stamps, rows = oxts
        return ImuSamples(stamps, rows[:, OXTS_GYRO].copy(), rows[:, OXTS_ACCEL].copy(), "oxts")

    def ground_truth(self) -> GroundTruth | None:
        """OXTS poses relative to the first, moved into the LiDAR frame when calib is present."""
        oxts = self._read_oxts()
        if oxts is None:
            return None
        stamps, rows = oxts
        T = oxts_to_poses(rows)
        if self.T_lidar_imu is None:
            log.warning(
                "%s: no calib_imu_to_velo.txt; ground truth left in the OXTS frame", self.path
            )
        else:
            T = self.T_lidar_imu @ T @ inv_pose(self.T_lidar_imu)
        return GroundTruth(stamps, T)
