# SPDX-License-Identifier: MIT
"""Encoding of Sec. III-A against hand-computed matrices, and its invariants."""

import time

import numpy as np
import pytest

from cnnslam.geometry import rot_z
from cnnslam.lidar.encoding import (
    MIRROR_SIGN,
    Encoder,
    fill_rows,
    mirror_columns,
    rotated_encodings,
    scaled_world,
    warp_older,
)
from cnnslam.types import Scan


def _point(az_deg: float, depth: float, z: float) -> list[float]:
    a = np.radians(az_deg)
    return [depth * np.cos(a), depth * np.sin(a), z]


def _random_cloud(rng, n: int, rings: int):
    """n points 2-40 m away on rings 0..rings-1, each inside its 1 deg cone (away from the
    edges, where float rounding may pick either): (xyz, intensity, ring)."""
    az = rng.integers(-180, 180, n) + rng.uniform(0.1, 0.9, n)
    d, z = rng.uniform(2, 40, n), rng.uniform(-2, 3, n)
    xyz = np.array([_point(a, r, h) for a, r, h in zip(az, d, z, strict=True)])
    return xyz, rng.random(n), rng.integers(0, rings, n)


def test_shape_per_resolution_and_rings():
    for rings in (16, 32, 64, 128):
        assert Encoder(rings).shape == (3, rings, 360)
    assert Encoder(64, 0.2).cols == 1800


def test_hand_computed_cells_and_interpolation():
    enc = Encoder(2, resolution_deg=90.0, height_norm_m=2.0)  # 4 columns: [-180,-90) .. [90,180)
    xyz = np.array(
        [
            _point(-135, 4.0, 1.0),  # row 0, col 0
            _point(-135, 2.0, 3.0),  # row 0, col 0: means depth 3, z 2
            _point(45, 0.5, -2.0),  # row 0, col 2: depth below the 1 m floor
        ]
    )
    m = enc.encode(xyz, np.array([0.2, 0.4, 0.9]), np.array([0, 0, 0]))
    assert m.shape == (3, 2, 4) and m.dtype == np.float32
    np.testing.assert_allclose(m[:, 0, 0], [1.0, np.log(3.0), 0.3], rtol=1e-6)
    np.testing.assert_allclose(m[:, 0, 2], [-1.0, 0.0, 0.9], atol=1e-6)
    # Col 1 lies halfway between cols 0 and 2; col 3 between col 2 and col 0 (wrapping).
    np.testing.assert_allclose(m[:, 0, 1], (m[:, 0, 0] + m[:, 0, 2]) / 2, rtol=1e-6)
    np.testing.assert_allclose(m[:, 0, 3], (m[:, 0, 0] + m[:, 0, 2]) / 2, rtol=1e-6)
    assert not m[:, 1].any()  # a ring without points stays 0


def test_a_scan_without_points_is_all_zero_like_an_empty_ring():
    m = Encoder(16).encode(np.zeros((0, 3)), np.zeros(0), np.zeros(0, np.int64))
    assert m.shape == (3, 16, 360) and m.dtype == np.float32 and not m.any()


def test_wrap_around_interpolation_weights():
    m = np.zeros((1, 1, 6), np.float32)
    filled = np.zeros((1, 6), bool)
    m[0, 0, 1], m[0, 0, 4] = 3.0, 6.0
    filled[0, [1, 4]] = True
    out = fill_rows(m, filled)[0, 0]
    # Across the seam: 4 -> 5 -> 0 -> 1 goes 6, 5, 4, 3.
    np.testing.assert_allclose(out, [4.0, 3.0, 4.0, 5.0, 6.0, 5.0])
    single = fill_rows(m * filled[None] * [[[0, 1, 0, 0, 0, 0]]], filled * [[0, 1, 0, 0, 0, 0]] > 0)
    np.testing.assert_allclose(single[0, 0], 3.0)


def test_column_zero_starts_behind_and_yaw_is_a_shift():
    enc = Encoder(4, resolution_deg=1.0)
    m = enc.encode(np.array([_point(-179.5, 5, 0), _point(0.5, 5, 0)]), np.ones(2), [1, 1])
    assert m[2, 1, 0] == 1 and m[1, 1, 180] == pytest.approx(np.log(5))
    rng = np.random.default_rng(1)
    xyz = rng.uniform(-30, 30, (4000, 3))
    inten, ring = rng.random(4000), rng.integers(0, 4, 4000)
    base = enc.encode(xyz, inten, ring)
    # Rotate by 7 cones exactly; compare cells away from cone borders (points off by rounding).
    rot = enc.encode(xyz @ rot_z(np.radians(7.0)).T, inten, ring)
    np.testing.assert_allclose(np.roll(base, 7, axis=2), rot, atol=1e-4)
    cands = rotated_encodings(enc, xyz, inten, ring, "z", np.radians([-2.0, 0.0, 7.0]))
    np.testing.assert_allclose(cands[2], rot, atol=1e-4)
    np.testing.assert_allclose(cands[1], base, atol=1e-6)


def test_fine_yaw_shift_matches_rotated_points_on_filled_cells():
    enc = Encoder(8, resolution_deg=0.2)
    rng = np.random.default_rng(2)
    az = rng.uniform(-180, 180, 20000)
    az = (np.floor((az + 180) / 0.2) + 0.5) * 0.2 - 180  # cone centres: no border ambiguity
    xyz = np.array([_point(a, 10, 1) for a in az[:3000]])
    ring = rng.integers(0, 8, 3000)
    a = np.radians(5 * 0.2)
    np.testing.assert_allclose(
        np.roll(enc.encode(xyz, np.ones(3000), ring), 5, axis=2),
        enc.encode(xyz @ rot_z(a).T, np.ones(3000), ring),
        atol=1e-4,
    )


def test_horizontal_axis_candidates_change_heights():
    enc = Encoder(4)
    xyz = np.array([_point(0.5, 10, 0.0)])
    c = rotated_encodings(enc, xyz, np.ones(1), [0], "y", np.radians([0.0, 1.0]))
    # Pitching by +1 deg about y moves a point ahead of the sensor down by 10 sin(1 deg).
    assert c[1, 0, 0, 180] == pytest.approx(-10 * np.sin(np.radians(1.0)) / 3.0, rel=1e-4)


def test_encode_scan_and_speed():
    rng = np.random.default_rng(0)
    n = 120_000
    scan = Scan(
        0,
        rng.normal(size=(n, 3)).astype(np.float32) * 20,
        rng.random(n, dtype=np.float32),
        rng.integers(0, 64, n).astype(np.int16),
    )
    enc = Encoder(64)
    m = enc.encode_scan(scan)
    assert m.shape == (3, 64, 360) and np.isfinite(m).all()
    best = min(_timed(enc, scan) for _ in range(5))
    assert best < 0.02  # 5 ms on an idle core; generous for a shared CI machine


def _timed(enc, scan):
    t = time.perf_counter()
    enc.encode_scan(scan)
    return time.perf_counter() - t


def test_mirror_columns_is_the_encoding_of_the_reflected_scan():
    enc = Encoder(4)
    xyz, inten, ring = _random_cloud(np.random.default_rng(5), 3000, rings=4)
    m = enc.encode(xyz, inten, ring)
    reflected = enc.encode(xyz * [1.0, -1.0, 1.0], inten, ring)
    # Equal but for float rounding of the interpolation weights (w against 1 - w).
    np.testing.assert_allclose(mirror_columns(m), reflected, atol=1e-5)
    # Hand-computed: azimuth +30.5 deg is cone 210, its mirror -30.5 deg cone 149 = 359 - 210.
    one = enc.encode(np.array([_point(30.5, 10.0, 1.0)]), np.array([0.5]), np.array([0]))
    assert mirror_columns(one)[1, 0, 149] == one[1, 0, 210] == np.float32(np.log(10.0))
    # The motion in the mirror: t -> M t, R -> M R M; M R M's rotation vector is MIRROR_SIGN * w.
    from cnnslam.geometry import so3_exp, so3_log

    M, w = np.diag([1.0, -1.0, 1.0]), np.array([0.1, -0.2, 0.3])
    np.testing.assert_allclose(so3_log(M @ so3_exp(w) @ M), MIRROR_SIGN[3:] * w, atol=1e-12)


def test_scaled_world_is_the_encoding_of_the_scaled_scan():
    enc = Encoder(5)
    xyz, inten, ring = _random_cloud(np.random.default_rng(8), 2000, rings=4)  # ring 4 empty
    m = enc.encode(xyz, inten, ring)
    for s in (0.8, 1.25):
        np.testing.assert_allclose(
            scaled_world(m, s), enc.encode(xyz * s, inten, ring), rtol=1e-5, atol=1e-5
        )
    # Hand-computed: one point 10 m away, 1.5 m up, the world twice as large.
    one = enc.encode(np.array([_point(30.5, 10.0, 1.5)]), np.array([0.5]), np.array([0]))
    big = scaled_world(one, 2.0)
    assert big[0, 0, 210] == np.float32(1.0)  # 3 m / H
    assert big[1, 0, 210] == np.float32(np.log(10.0)) + np.float32(np.log(2.0))
    assert big[2, 0, 210] == np.float32(0.5)
    assert not big[:, 1:].any()  # the empty rings stay empty
    # Batches of frames [K, 3, rings, cols] alike.
    np.testing.assert_array_equal(scaled_world(np.stack([one, m]), 2.0)[0], big)


def test_warp_moves_the_cells_as_points_and_keeps_empty_rings():
    enc = Encoder(3)
    xyz, inten, ring = _random_cloud(np.random.default_rng(9), 3000, rings=2)  # ring 2 empty
    m = enc.encode(xyz, inten, ring)
    np.testing.assert_allclose(enc.warp(m, np.eye(4)), m, atol=1e-6)  # each cell where it was
    T = np.eye(4)
    T[:3, :3] = rot_z(np.radians(3.0))  # three whole cones: a column shift
    np.testing.assert_allclose(enc.warp(m, T), np.roll(m, 3, axis=-1), atol=1e-5)
    # Hand-computed: a ring 10 m around the sensor, 1.5 m up, seen from 1 m further forward.
    az = np.arange(360) - 179.5
    circle = np.array([_point(a, 10.0, 1.5) for a in az])
    c = enc.encode(circle, np.full(360, 0.25), np.zeros(360, int))
    T = np.eye(4)
    T[0, 3] = -1.0  # the points in the frame of a sensor 1 m ahead
    w = enc.warp(c, T)
    assert w[1, 0, 180] == pytest.approx(np.log(9.0), abs=1e-3)  # ahead: 9 m away now
    assert w[1, 0, 0] == pytest.approx(np.log(11.0), abs=1e-3)  # behind: 11 m
    np.testing.assert_allclose(w[0, 0], 0.5, atol=1e-6)  # heights kept
    np.testing.assert_allclose(w[2, 0], 0.25, atol=1e-6)
    assert not w[:, 1:].any()  # the empty rings stay empty
    with pytest.raises(ValueError, match="expected a matrix"):
        enc.warp(c[:, :2], T)


def test_warp_by_elevation_gives_each_point_the_ring_of_its_new_elevation():
    # Hand-computed: flat ground 2 m below the sensor, rings 4, 6 and 8 m away (elevations
    # -26.6, -18.4, -14.0 deg), seen from 2 m further forward.
    enc = Encoder(3)
    az = np.arange(360) - 179.5
    pts = np.array([_point(a, d, -2.0) for d in (4.0, 6.0, 8.0) for a in az])
    m = enc.encode(pts, np.full(len(pts), 0.5), np.repeat([0, 1, 2], 360))
    np.testing.assert_allclose(enc.warp(m, np.eye(4), by_elevation=True), m, atol=1e-6)
    T = np.eye(4)
    T[0, 3] = -2.0
    w = enc.warp(m, T, by_elevation=True)
    # Ahead, the 6 m ring is now 4 m away, where the lowest ring looks; the 8 m ring, 6 m.
    # The 4 m ring, now 2 m away at -45 deg, is below every ring: dropped.
    assert w[1, 0, 180] == pytest.approx(np.log(4.0), abs=1e-3)
    assert w[1, 1, 180] == pytest.approx(np.log(6.0), abs=1e-3)
    # Behind, the 4 m ring is 6 m away now, in the middle ring.
    assert w[1, 1, 0] == pytest.approx(np.log(6.0), abs=1e-3)
    np.testing.assert_allclose(w[0], -2.0 / 3.0, atol=1e-6)  # the ground stays 2 m down
    # Kept rings instead: the ring looking 4 m away holds what is 2 m ahead.
    assert enc.warp(m, T)[1, 0, 180] == pytest.approx(np.log(2.0), abs=1e-3)


def test_warp_older_puts_every_older_frame_into_the_current_one():
    enc = Encoder(3)
    xyz, inten, ring = _random_cloud(np.random.default_rng(10), 3000, rings=3)
    frames = np.stack([enc.encode(xyz, inten, ring)] * 3)
    step = np.eye(4)
    step[:3, :3] = rot_z(np.radians(2.0))  # each step turns by two cones
    out = warp_older(enc, frames, np.stack([step, step]))
    np.testing.assert_array_equal(out[2], frames[2])  # the current frame as it was
    np.testing.assert_allclose(out[1], np.roll(frames[1], -2, axis=-1), atol=1e-5)
    np.testing.assert_allclose(out[0], np.roll(frames[0], -4, axis=-1), atol=1e-5)
