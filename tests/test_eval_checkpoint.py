# SPDX-License-Identifier: MIT
"""tools/eval_checkpoint.py --world-scale: a model that reads the motion from the geometry
keeps its estimates when the world is scaled, one that recalls a speed is read 1 / S short."""

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))

from eval_checkpoint import ScaledWorld  # noqa: E402

from cnnslam.lidar.encoding import Encoder  # noqa: E402


class _Fake:
    """push -> (forward motion, variance) from the frame: the mean depth of ring 0 (a geometric
    reading, which grows with the world) or a constant 1 m (a remembered speed)."""

    def __init__(self, geometric: bool) -> None:
        self.geometric = geometric
        self.settings = "hdl64e"  # attributes pass through the wrapper

    def push(self, image):
        d = float(np.exp(image[1, 0]).mean()) if self.geometric else 1.0
        return np.array([d, 0.0, 0.0]), np.full(3, 0.04)


def test_world_scale_keeps_a_geometric_reading_and_shrinks_a_remembered_one():
    enc = Encoder(2)
    az = np.radians(np.arange(-179.5, 180, 1.0))
    xyz = np.c_[8 * np.cos(az), 8 * np.sin(az), np.full(az.size, -1.5)]
    frame = enc.encode(xyz, np.full(az.size, 0.3), np.zeros(az.size, int))
    for s in (0.9, 1.1):
        geo = ScaledWorld(_Fake(True), s)
        t, var = geo.push(frame)
        np.testing.assert_allclose(t, [8.0, 0, 0], rtol=1e-5)  # 8 s m read, divided by s
        np.testing.assert_allclose(var, 0.04 / s**2)
        prior = ScaledWorld(_Fake(False), s)
        np.testing.assert_allclose(prior.push(frame)[0], [1 / s, 0, 0])
        assert geo.settings == "hdl64e"


def test_speed_table_gives_the_path_ratio_of_each_bin_of_true_step_length():
    from eval_checkpoint import speed_table

    along_x = np.array([[1.0, 0.0, 0.0]])
    d_gt = np.array([0.2, 0.4, 1.6, 1.7, 3.0])[:, None] * along_x
    d_est = np.array([0.2, 0.2, 1.2, 1.35, 3.3])[:, None] * along_x
    rows = speed_table(d_gt, d_est)
    # 0-0.5: 0.4 of 0.6; 1.5-1.8: 2.55 of 3.3; over 2.5: 3.3 of 3.0; the empty bins left out.
    assert [r.split() for r in rows[1:]] == [
        ["0.0-0.5", "2", f"{0.4 / 0.6:.4f}"],
        ["1.5-1.8", "2", f"{2.55 / 3.3:.4f}"],
        [">=", "2.5", "1", "1.1000"],
    ]


def test_stretches_give_each_runs_path_ratio_step_and_grade():
    from eval_checkpoint import stretches

    # Six 1 m steps: the first three on the flat read 1.1 m, the last three climb 0.1 m each
    # (along a 10 % grade) and read 0.9 of their length.
    true = np.array([[1.0, 0, 0]] * 3 + [[np.sqrt(0.99), 0, 0.1]] * 3)
    est = np.r_[true[:3] * 1.1, true[3:] * 0.9]
    z = np.r_[0.0, 0.0, 0.0, 0.0, 0.1, 0.2, 0.3]
    rows = stretches(true, est, z, 2)
    assert [(r[0], r[1]) for r in rows] == [(0, 3), (3, 3)]
    np.testing.assert_allclose([r[2:] for r in rows], [[1.1, 1.0, 0.0], [0.9, 1.0, 0.1]])
    # More runs than frames: empty runs are left out, none is lost.
    assert sum(r[1] for r in stretches(true, est, z, 8)) == 6
