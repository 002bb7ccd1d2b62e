# SPDX-License-Identifier: MIT
"""Beam tables of spinning LiDARs: elevations (ring 0 = lowest beam), azimuth step, rate, ranges."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from cnnslam.errors import SimulationError


@dataclass(frozen=True)
class SensorModel:
    """A spinning multi-beam LiDAR as the simulator and the ring recovery see it."""

    name: str
    elevations_deg: np.ndarray = field(repr=False)  # (rings,) ascending: ring 0 = lowest beam
    azimuth_step_deg: float  # horizontal angle between two firings of one laser
    rate_hz: float  # revolutions per second
    min_range_m: float
    max_range_m: float
    range_noise_sigma_m: float  # 1-sigma range error on a good target
    beam_divergence_rad: float  # full-angle divergence of one beam
    mount_height_m: float = 1.73  # sensor origin above the road, as on the KITTI car
    min_detect_reflectivity: float = 0.02  # weakest diffuse target detectable at 10 m

    @property
    def rings(self) -> int:
        """Number of lasers."""
        return int(len(self.elevations_deg))

    @property
    def columns(self) -> int:
        """Firings of one laser per revolution."""
        return int(round(360.0 / self.azimuth_step_deg))

    @property
    def period_s(self) -> float:
        """Duration of one sweep."""
        return 1.0 / self.rate_hz


def _hdl64e_kitti() -> np.ndarray:
    # Two laser blocks as calibrated on the KITTI car: the upper one ~1/3 deg apart, the lower
    # one ~1/2 deg apart (Geiger et al. 2013 and the HDL-64E S2 manual: +2.0 .. -24.8 deg).
    upper = np.linspace(2.0, -8.33, 32)
    lower = np.linspace(-8.83, -24.8, 32)
    return np.sort(np.concatenate([upper, lower]))


# VLP-32C user manual, table of vertical angles (deg).
_VLP32C = np.array([
    -25.0, -15.639, -11.31, -8.843, -7.254, -6.148, -5.333, -4.667, -4.0, -3.667, -3.333, -3.0,
    -2.667, -2.333, -2.0, -1.667, -1.333, -1.0, -0.667, -0.333, 0.0, 0.333, 0.667, 1.0, 1.333,
    1.667, 2.333, 3.333, 4.667, 7.0, 10.333, 15.0,
])  # fmt: skip

SENSORS: dict[str, SensorModel] = {
    # HDL-64E: 1/6 deg azimuth step = ~2160 firings a turn, as KITTI scans hold per beam.
    "hdl64e": SensorModel(
        name="hdl64e", elevations_deg=_hdl64e_kitti(), azimuth_step_deg=1 / 6, rate_hz=10.0,
        min_range_m=0.9, max_range_m=120.0, range_noise_sigma_m=0.02, beam_divergence_rad=2.0e-3,
    ),
    "vlp16": SensorModel(
        name="vlp16", elevations_deg=np.linspace(-15.0, 15.0, 16), azimuth_step_deg=0.2,
        rate_hz=10.0, min_range_m=0.5, max_range_m=100.0, range_noise_sigma_m=0.03,
        beam_divergence_rad=3.0e-3,
    ),
    "vlp32c": SensorModel(
        name="vlp32c", elevations_deg=_VLP32C, azimuth_step_deg=0.2, rate_hz=10.0,
        min_range_m=0.5, max_range_m=200.0, range_noise_sigma_m=0.03, beam_divergence_rad=3.0e-3,
    ),
    # Ouster OS1 rev. C datasheets: 33.2 deg (64 beams) and 45 deg (128 beams) uniform spread.
    "os1-64": SensorModel(
        name="os1-64", elevations_deg=np.linspace(-16.6, 16.6, 64), azimuth_step_deg=360 / 1024,
        rate_hz=10.0, min_range_m=0.3, max_range_m=120.0, range_noise_sigma_m=0.03,
        beam_divergence_rad=3.1e-3,
    ),
    "os1-128": SensorModel(
        name="os1-128", elevations_deg=np.linspace(-22.5, 22.5, 128), azimuth_step_deg=360 / 1024,
        rate_hz=10.0, min_range_m=0.3, max_range_m=120.0, range_noise_sigma_m=0.03,
        beam_divergence_rad=3.1e-3,
    ),
}  # fmt: skip


def get_sensor(name: str) -> SensorModel:
    """The sensor model of a name in SENSORS."""
    try:
        return SENSORS[name.lower()]
    except KeyError:
        raise SimulationError(
            f"--sensor {name!r} is unknown; valid values: {', '.join(SENSORS)}"
        ) from None
