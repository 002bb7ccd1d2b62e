# SPDX-License-Identifier: MIT
"""The laser (ring) index of each point, for logs that do not record it.

Convention: ring 0 is the LOWEST beam, as the Velodyne ROS driver numbers them.
"""

from __future__ import annotations

import logging

import numpy as np

log = logging.getLogger(__name__)

HDL64_RINGS = 64
# Points nearer than this to the sweep cut may jitter over it; farther ones belong to a sweep.
_CUT_MARGIN_DEG = 30.0


def kitti_rings_from_order(
    xyz: np.ndarray, num_rings: int = HDL64_RINGS, cut_deg: float = 0.0, warn: bool = True
) -> np.ndarray:
    """Ring of each point of a KITTI HDL-64E scan, recovered from the recorded point order.

    KITTI stores the scan beam by beam, top beam first, each beam one counter-clockwise sweep
    that starts and ends at the forward axis. Azimuth measured from `cut_deg` in [0, 360) drops
    by more than 180 deg where a new beam starts. Points jittering back and forth over the cut
    make several such drops in a row: only the first drop of a cluster counts, a cluster being
    the drops with no point away from the cut (by `_CUT_MARGIN_DEG`) between them, and only when
    points away from the cut lie both before it and after it (a real sweep on either side).
    """
    xyz = np.asarray(xyz)
    if len(xyz) == 0:
        return np.zeros(0, dtype=np.int16)
    phi = np.mod(np.degrees(np.arctan2(xyz[:, 1], xyz[:, 0])) - cut_deg, 360.0)
    away = (phi > _CUT_MARGIN_DEG) & (phi < 360.0 - _CUT_MARGIN_DEG)
    away_before = np.concatenate([[0], np.cumsum(away)])  # away points before index i
    drops = np.flatnonzero(np.diff(phi) < -180.0) + 1
    cluster = away_before[drops]
    first = np.ones(len(drops), dtype=bool)
    first[1:] = cluster[1:] != cluster[:-1]
    real = drops[first & (cluster > 0) & (cluster < away_before[-1])]
    starts = np.zeros(len(xyz), dtype=np.int64)
    starts[real] = 1
    order = np.cumsum(starts)
    found = int(order[-1]) + 1
    if found > num_rings and warn:
        log.warning(
            "ring recovery found %d beam sweeps, expected at most %d; the extra points join "
            "the lowest ring",
            found,
            num_rings,
        )
    order = np.minimum(order, num_rings - 1)
    return (num_rings - 1 - order).astype(np.int16)


def elevation_deg(xyz: np.ndarray) -> np.ndarray:
    """Elevation angle of each point above the sensor's horizontal plane, degrees."""
    xyz = np.asarray(xyz, dtype=np.float64)
    return np.degrees(np.arctan2(xyz[:, 2], np.hypot(xyz[:, 0], xyz[:, 1])))


def rings_from_elevation(xyz: np.ndarray, elevations_deg: np.ndarray) -> np.ndarray:
    """Ring of each point as the beam of nearest elevation (ring 0 = lowest beam of the table)."""
    beams = np.sort(np.asarray(elevations_deg, dtype=np.float64))
    if len(beams) == 0:
        raise ValueError("rings_from_elevation: empty beam elevation table")
    # Boundaries halfway between neighbouring beams: searchsorted gives the nearest beam.
    mids = 0.5 * (beams[1:] + beams[:-1])
    return np.searchsorted(mids, elevation_deg(xyz)).astype(np.int16)


def _table_fit(elev: np.ndarray, beams: np.ndarray) -> tuple[float, float]:
    """How well elevations fall on a beam table: the fraction of points within a quarter of the
    local beam spacing of their nearest beam, and the fraction of beams that hold points."""
    beams = np.sort(beams)
    ring = np.searchsorted(0.5 * (beams[1:] + beams[:-1]), elev)
    gaps = np.diff(beams)
    spacing = np.minimum(np.r_[gaps[:1], gaps], np.r_[gaps, gaps[-1:]])
    on_beam = np.abs(elev - beams[ring]) < 0.25 * spacing[ring]
    counts = np.bincount(ring, minlength=len(beams))
    occupied = counts > max(0.001 * len(elev), 3)
    return float(on_beam.mean()), float(occupied.mean())


def _kitti_order_fits(xyz: np.ndarray, ring: np.ndarray, num_rings: int) -> bool:
    """KITTI's point order gave one sweep per beam: as many sweeps as beams, each at its own
    elevation, the elevations rising with the ring index."""
    far = np.hypot(xyz[:, 0], xyz[:, 1]) > 5.0
    elev, r = elevation_deg(xyz[far]), ring[far]
    counts = np.bincount(r, minlength=num_rings)
    # The lowest beams hit the ground nearer than 5 m and the top ones may see only sky: the
    # beams with enough far points decide.
    present = np.flatnonzero(counts >= 20)
    if len(present) < 0.75 * num_rings:
        return False
    med = np.array([np.median(elev[r == k]) for k in present])
    spread = np.array(
        [np.percentile(np.abs(elev[r == k] - m), 90) for k, m in zip(present, med, strict=True)]
    )
    # Real HDL-64E beams spread up to ~0.8 deg about their median (laser origin offsets); a
    # point order that is not KITTI's mixes beams over tens of degrees.
    return bool(np.all(np.diff(med) > 0) and np.median(spread) < 1.5)


class RingFiller:
    """Gives every scan its ring indices: the log's own `ring` field; else the beam table named
    in the config; else, decided on the first scan, KITTI's point order or the beam table whose
    elevations the points fall on. `method` says which way was used."""

    def __init__(self, sensor: str | None = None) -> None:
        from cnnslam.lidar.sensors import get_sensor

        self.elevations = None if sensor is None else get_sensor(sensor).elevations_deg
        self.method: str | None = None if sensor is None else f"beam table {sensor} (config)"
        self.n_rings: int | None = None if sensor is None else len(self.elevations)
        self._kitti_order = False

    def __call__(self, scan):
        if scan.ring is not None:
            if self.method is None:
                self.method = "ring field"
                self.n_rings = int(scan.ring.max()) + 1 if len(scan) else 0
            return scan
        if self.method is None:
            self._decide(scan.xyz)
        if self._kitti_order:
            scan.ring = kitti_rings_from_order(scan.xyz, num_rings=HDL64_RINGS)
        else:
            scan.ring = rings_from_elevation(scan.xyz, self.elevations)
        return scan

    def _decide(self, xyz: np.ndarray) -> None:
        from cnnslam.errors import InputError
        from cnnslam.lidar.sensors import SENSORS

        ring = kitti_rings_from_order(xyz, num_rings=HDL64_RINGS, warn=False)
        if _kitti_order_fits(xyz, ring, HDL64_RINGS):
            self._kitti_order, self.n_rings = True, HDL64_RINGS
            self.method = "KITTI point order"
            log.info("rings: the clouds have no ring field; recovered from the KITTI point order")
            return
        far = np.hypot(xyz[:, 0], xyz[:, 1]) > 5.0
        elev = elevation_deg(xyz[far])
        fits = []
        for name, sensor in SENSORS.items():
            on_beam, occupied = _table_fit(elev, sensor.elevations_deg)
            if on_beam > 0.8 and occupied > 0.8:
                fits.append((on_beam * occupied, -sensor.rings, name))
        if not fits:
            raise InputError(
                "the point clouds have no ring field, and neither the KITTI point order nor the "
                f"elevations of a known beam table ({', '.join(SENSORS)}) fit them: name the "
                "sensor with input.sensor"
            )
        name = max(fits)[2]
        self.elevations = SENSORS[name].elevations_deg
        self.n_rings = len(self.elevations)
        self.method = f"elevations of the {name} beam table"
        log.info("rings: the clouds have no ring field; the elevations fit the %s table", name)
