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
    xyz: np.ndarray, num_rings: int = HDL64_RINGS, cut_deg: float = 0.0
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
    if found > num_rings:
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
