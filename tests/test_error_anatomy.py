# SPDX-License-Identifier: MIT
"""tools/error_anatomy.py: strided estimates, the response by step length, the oracles."""

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))

from error_anatomy import (  # noqa: E402
    exact_axes,
    exact_in_range,
    response,
    scale_per_run,
    strided,
    turn_removed,
)

from cnnslam.geometry import rot_y, rot_z  # noqa: E402


class Differencer:
    """A stand-in translation model: the current frame's value minus the one before, as x."""

    def reset(self):
        self.prev = None

    def push(self, image):
        prev, self.prev = self.prev, float(image.ravel()[0])
        return None if prev is None else (np.array([self.prev - prev, 0.0, 0.0]), np.eye(3))


def test_strided_feeds_every_kth_frame_in_interleaved_streams():
    images = np.arange(7, dtype=np.float32)[:, None] ** 2  # frame i holds i^2
    out = strided(Differencer(), images, 2)
    assert np.isnan(out[:2]).all()
    np.testing.assert_allclose(out[2:, 0], [4 - 0, 9 - 1, 16 - 4, 25 - 9, 36 - 16])
    np.testing.assert_allclose(strided(Differencer(), images, 1)[1:, 0], np.diff(images[:, 0]))


def test_response_is_the_length_read_along_the_true_step_per_bin():
    true = np.array([[1.0, 0, 0]] * 3 + [[0.2, 0, 0]] * 2)
    est = np.array([[1.1, 0.3, 0], [1.1, -0.3, 0], [np.nan] * 3, [0.3, 0, 0], [0.2, 0, 0]])
    rows = response(true, est)
    # Slow bin: (0.3 + 0.2) / 0.4; the 1 m bin: 1.1 along the step whatever the sideways part,
    # the frame without an estimate left out.
    assert [(lo, n) for lo, _, n, _ in rows] == [(0.0, 2), (0.9, 2)]
    np.testing.assert_allclose([r for *_, r in rows], [1.25, 1.1])


def test_oracles_take_away_one_kind_of_error():
    true = np.tile([1.0, 0.1, 0.0], (20, 1))
    est = true * np.r_[np.full(10, 1.1), np.full(10, 0.9)][:, None]
    np.testing.assert_allclose(scale_per_run(est, true, 10), true)
    whole = scale_per_run(est, true, 20)  # one log-wide scale: both halves keep their error
    np.testing.assert_allclose(whole, est)
    slow = true.copy()
    slow[:5] *= 0.4  # 0.4 m steps
    got = exact_in_range(est, slow, 0.0, 0.6)
    np.testing.assert_allclose(got[:5], slow[:5])
    np.testing.assert_allclose(got[5:], est[5:])
    got = exact_axes(est, true, [1, 2])
    np.testing.assert_allclose(got[:, 0], est[:, 0])
    np.testing.assert_allclose(got[:, 1:], true[:, 1:])


def test_turn_oracle_takes_away_only_the_error_linear_in_the_turn():
    rng = np.random.default_rng(0)
    pitch = rng.uniform(-0.01, 0.01, 50)
    yaw = rng.uniform(-0.02, 0.02, 50)
    rot = np.array([rot_y(p) @ rot_z(y) for p, y in zip(pitch, yaw, strict=True)])
    true = np.column_stack([rng.uniform(0.5, 1.5, 50), rng.normal(0, 0.05, 50), np.zeros(50)])
    u = true / np.linalg.norm(true, axis=1)[:, None]
    linear = (1.5 * yaw - 4.0 * pitch)[:, None] * u  # wrong in proportion to the turn
    np.testing.assert_allclose(turn_removed(true + linear, true, rot), true, atol=1e-6)
    # An error across the step, a constant (the log's scale), or one the turn does not explain,
    # stays.
    side = np.column_stack([-u[:, 1], u[:, 0], np.zeros(50)]) * 0.03
    np.testing.assert_allclose(turn_removed(true + side, true, rot), true + side, atol=1e-9)
    bias = turn_removed(true + 0.05 * u, true, rot) - true
    assert np.linalg.norm(bias) > 0.9 * np.linalg.norm(0.05 * u)
    noise = rng.normal(0, 0.05, 50)[:, None] * u
    left = turn_removed(true + noise, true, rot) - true
    assert np.linalg.norm(left) > 0.8 * np.linalg.norm(noise)
