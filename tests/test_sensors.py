# SPDX-License-Identifier: MIT
"""Beam tables of the supported LiDARs."""

import numpy as np
import pytest

from cnnslam.errors import SimulationError
from cnnslam.lidar.sensors import SENSORS, get_sensor


def test_hdl64e_matches_the_kitti_mount():
    s = get_sensor("hdl64e")
    el = s.elevations_deg
    assert s.rings == 64
    assert el[0] == pytest.approx(-24.8, abs=0.1) and el[-1] == pytest.approx(2.0, abs=0.1)
    assert 1900 <= s.columns <= 2200 and s.rate_hz == 10.0
    gaps = np.diff(el)
    # Lower block ~1/2 deg apart, upper block ~1/3 deg apart.
    assert np.allclose(gaps[:31], 0.5, atol=0.05) and np.allclose(gaps[33:], 1 / 3, atol=0.02)
    assert s.mount_height_m == pytest.approx(1.73)


@pytest.mark.parametrize("name", list(SENSORS))
def test_beam_tables_are_ascending(name):
    s = get_sensor(name)
    assert s.rings == len(s.elevations_deg) and s.rings in (16, 32, 64, 128)
    assert np.all(np.diff(s.elevations_deg) > 0), "ring 0 must be the lowest beam"
    assert 0 < s.min_range_m < s.max_range_m and s.range_noise_sigma_m > 0


def test_unknown_sensor_names_the_valid_ones():
    with pytest.raises(SimulationError, match="hdl64e.*vlp16"):
        get_sensor("hdl32")
