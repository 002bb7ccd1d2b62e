# SPDX-License-Identifier: MIT
"""A spinning LiDAR ray-cast into the world with Open3D/Embree, one pose per firing column.

Like a real uncompensated sensor, each point is reported in the sensor frame at its own firing
time, so motion distorts the sweep. The sweep starts at the back 50 ms before the stamp, faces
forward (azimuth 0) at the stamp and turns clockwise seen from above (azimuth decreasing).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import open3d as o3d

from cnnslam.lidar.sensors import SensorModel
from cnnslam.simulation.motion import Trajectory
from cnnslam.simulation.world import MATERIAL_DROPOUT, Traffic, World
from cnnslam.types import Scan

# The KITTI car's body hides the lowest beams: half-angles (deg) of the blocked sectors ahead and
# behind, by beam elevation, measured on KITTI 00 scans 0-1 (empty 1-deg cells in both), times
# 1.5 for the roof rack and antennas that cut other, narrower gaps in the same beams.
_SHADOW_ELEV_DEG = np.array([-24.8, -24.3, -23.8, -23.3, -22.7, -22.2, -21.7, -21.2, -20.7,
                             -20.2, -19.7, -19.1, -18.6])  # fmt: skip
_SHADOW_FRONT_DEG = 1.5 * np.array([20, 19, 18, 17, 13, 14, 10, 0, 0, 0, 0, 0, 0], float)
_SHADOW_BACK_DEG = 1.5 * np.array([34, 30, 28, 28, 27, 26, 22, 24, 22, 22, 21, 12, 0], float)


def ego_shadow(elevations_deg: np.ndarray, azimuth_rad: np.ndarray) -> np.ndarray:
    """(columns, rings) mask of beams that hit the ego car (KITTI's) rather than the world."""
    el = np.asarray(elevations_deg, float)
    front = np.interp(el, _SHADOW_ELEV_DEG, _SHADOW_FRONT_DEG, left=_SHADOW_FRONT_DEG[0], right=0.0)
    back = np.interp(el, _SHADOW_ELEV_DEG, _SHADOW_BACK_DEG, left=_SHADOW_BACK_DEG[0], right=0.0)
    az = np.degrees(np.abs(np.angle(np.exp(1j * azimuth_rad))))[:, None]  # 0 ahead, 180 behind
    return (az < front[None]) | (180.0 - az < back[None])


@dataclass(frozen=True)
class ReturnModel:
    """Detection and intensity model; defaults tuned toward KITTI's HDL-64E scans."""

    detect_power: float = 2.5e-5  # rho * cos / r^2 at which half the returns are detected
    detect_softness: float = 0.35  # spread of the detection sigmoid in log-power
    grazing_cos: float = 0.03  # below this incidence cosine hardly any return
    base_dropout: float = 0.01  # random losses on any target
    intensity_gain: float = 1.2
    intensity_noise: float = 0.03  # additive 1-sigma on the 0..1 scale
    weak_echo_p_det: float = 0.6  # detected echoes weaker than this read intensity 0


class LidarSimulator:
    """Casts one sweep of a SensorModel from a Trajectory into a World (plus moving traffic)."""

    def __init__(
        self,
        sensor: SensorModel,
        world: World,
        traffic: Traffic | None = None,
        distortion: bool = True,
        noise: bool = True,
        returns: ReturnModel | None = None,
        ego_body: bool = True,
    ):
        self.sensor, self.world, self.traffic = sensor, world, traffic
        self.distortion, self.noise = distortion, noise
        self.returns = returns or ReturnModel()
        C, R = sensor.columns, sensor.rings
        # Column c fires at tau_c (s, relative to the stamp) facing azimuth az_c.
        frac = (np.arange(C) + 0.5) / C
        self.tau = (frac - 0.5) * sensor.period_s
        az = np.pi - 2 * np.pi * frac
        el = np.deg2rad(sensor.elevations_deg)
        self.dirs = np.stack(
            [
                np.cos(el)[None] * np.cos(az)[:, None],
                np.cos(el)[None] * np.sin(az)[:, None],
                np.broadcast_to(np.sin(el)[None], (C, R)),
            ],
            axis=-1,
        )  # (C, R, 3)
        self.ring = np.broadcast_to(np.arange(R, dtype=np.int16)[None], (C, R))
        self.visible = ~ego_shadow(sensor.elevations_deg, az).reshape(-1) if ego_body else None

    def scan(self, traj: Trajectory, t_s: float, stamp_ns: int, rng: np.random.Generator) -> Scan:
        """One sweep centred on time t_s (trajectory seconds), stamped stamp_ns."""
        s, ret = self.sensor, self.returns
        C, R = s.columns, s.rings
        times = t_s + (self.tau if self.distortion else np.zeros(C))
        T = traj.poses(times)  # (C, 4, 4)
        dirs = self.dirs
        if self.noise:  # where inside its footprint a beam finds its target
            dirs = dirs + rng.normal(0.0, s.beam_divergence_rad / 4, dirs.shape)
            dirs /= np.linalg.norm(dirs, axis=-1, keepdims=True)
        d_world = np.matmul(dirs, T[:, :3, :3].transpose(0, 2, 1))  # (C, R, 3)
        o_world = np.broadcast_to(T[:, None, :3, 3], (C, R, 3))
        rays = np.concatenate([o_world, d_world], axis=-1).reshape(-1, 6).astype(np.float32)
        scene, mesh = self.world.static_scene(T[C // 2, :2, 3], s.max_range_m)
        hit = scene.cast_rays(o3d.core.Tensor(rays))
        t_hit = hit["t_hit"].numpy()
        prim = hit["primitive_ids"].numpy().astype(np.int64)
        normal = hit["primitive_normals"].numpy()
        ok = np.isfinite(t_hit)
        refl = np.zeros(len(t_hit), np.float32)
        mat_drop = np.zeros(len(t_hit), np.float32)
        refl[ok] = mesh.reflectivity[prim[ok]]
        mat_drop[ok] = MATERIAL_DROPOUT[mesh.material[prim[ok]]]
        if self.traffic is not None:
            moving = self.traffic.scene(t_s, T[C // 2, :3, 3], s.max_range_m)
            if moving is not None:
                mscene, mmesh = moving
                h2 = mscene.cast_rays(o3d.core.Tensor(rays))
                t2 = h2["t_hit"].numpy()
                nearer = t2 < t_hit
                if nearer.any():
                    p2 = h2["primitive_ids"].numpy().astype(np.int64)[nearer]
                    t_hit = np.where(nearer, t2, t_hit)
                    normal[nearer] = h2["primitive_normals"].numpy()[nearer]
                    refl[nearer] = mmesh.reflectivity[p2]
                    mat_drop[nearer] = MATERIAL_DROPOUT[mmesh.material[p2]]
                    ok = np.isfinite(t_hit)
        r = np.where(ok, t_hit, np.inf)  # directions are unit, so t_hit is the range in metres
        dw = d_world.reshape(-1, 3)
        cos = np.abs((normal * dw).sum(axis=1))
        keep = ok & (r > s.min_range_m) & (r < s.max_range_m)
        if self.visible is not None:
            keep &= self.visible
        if self.noise:
            # Missed returns: echo power of a diffuse target vs. the detector threshold, grazing
            # incidence, porous or transparent materials, and a small random loss.
            r_safe = np.where(keep, r, 1.0)
            power = np.maximum(refl * np.sqrt(np.maximum(cos, 1e-6)) / r_safe**2, 1e-12)
            p_det = 1.0 / (1.0 + np.exp(-np.log(power / ret.detect_power) / ret.detect_softness))
            p_det *= np.clip(cos / ret.grazing_cos, 0.0, 1.0) * (1.0 - mat_drop)
            p_det *= 1.0 - ret.base_dropout
            keep &= rng.random(len(r)) < p_det
            r = r + rng.normal(0.0, s.range_noise_sigma_m, len(r))
        # Intensity (KITTI scale): reflectivity, mildly shaded by incidence and range; echoes near
        # the detection threshold read 0, as ~8 % of KITTI's points do.
        rr = np.minimum(r, 200.0)
        inten = ret.intensity_gain * refl * (0.75 + 0.25 * cos) / (1.0 + (rr / 150.0) ** 2)
        if self.noise:
            inten = inten + rng.normal(0.0, ret.intensity_noise, len(inten))
            inten = np.where(p_det < ret.weak_echo_p_det, 0.0, inten)
        inten = np.clip(inten, 0.0, 1.0)
        # KITTI order: ring-major from the top laser down, each ring in firing order.
        order = np.arange(C * R).reshape(C, R).T[::-1].ravel()
        order = order[keep[order]]
        xyz = (self.dirs.reshape(-1, 3)[order] * r[order, None]).astype(np.float32)
        return Scan(
            stamp_ns=int(stamp_ns),
            xyz=xyz,
            intensity=inten[order].astype(np.float32),
            ring=self.ring.reshape(-1)[order].astype(np.int16),
            point_time=np.repeat(self.tau if self.distortion else np.zeros(C), R)[order].astype(
                np.float32
            ),
        )
