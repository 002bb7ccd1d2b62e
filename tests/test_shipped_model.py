# SPDX-License-Identifier: MIT
"""The models shipped in cnnslam/weights (and the classifiers in benchmarks/models): safe to
load, fit the HDL-64E encoding, give the outputs recorded when they were made, run the demo."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import torch

from cnnslam.nn import shipped
from cnnslam.nn.checkpoint import load_checkpoint
from cnnslam.nn.models import ClassifierRotationModel, RotationModel, TranslationModel

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = shipped.TRANSLATION
pytestmark = pytest.mark.skipif(not SHIPPED.is_file(), reason=f"{SHIPPED} not present")


SENSOR_OF_RINGS = {16: "vlp16", 32: "vlp32c", 64: "hdl64e", 128: "os1-128"}


def _drive(T: np.ndarray, seed: int, sensor: str = "hdl64e"):
    """The sensor's scan at time t (s) of a drive along poses T, 0.1 s apart, through an urban
    world of the given seed: scans(t, rng)."""
    from cnnslam.lidar.sensors import get_sensor
    from cnnslam.simulation.lidar import LidarSimulator
    from cnnslam.simulation.motion import Trajectory
    from cnnslam.simulation.world import World

    traj = Trajectory(T, 0.1)
    lidar = LidarSimulator(get_sensor(sensor), World("urban", traj.path(1.0, 1.73), seed=seed))
    return lambda t, rng: lidar.scan(traj, t, 0, rng)


def test_shipped_checkpoints_load_without_pickled_objects():
    for path, kinds in (
        (SHIPPED, ("t", "Rt")),
        (shipped.ROTATION, ("R",)),
        (shipped.REFINER, ("t",)),
    ):
        blob = torch.load(path, map_location="cpu", weights_only=True)
        assert "optimizer" not in blob  # stripped for shipping
        ckpt = load_checkpoint(path)
        assert ckpt.encoder == {
            "n_rings": 64,
            "resolution_deg": 1.0,
            "height_norm_m": 3.0,
            "min_depth_m": 1.0,
        }
        assert ckpt.net_config["kind"] in kinds


@pytest.mark.parametrize("rings", sorted(shipped.TRANSLATION_BY_RINGS))
def test_a_cnn_t_is_shipped_for_each_beam_count_and_encodes_alike(rings):
    path = shipped.translation_for(rings)
    assert "optimizer" not in torch.load(path, map_location="cpu", weights_only=True)
    ckpt = load_checkpoint(path)
    assert ckpt.encoder == {**load_checkpoint(shipped.TRANSLATION).encoder, "n_rings": rings}
    assert ckpt.net_config["kind"] == "t"
    assert shipped.translation_for(rings + 1) == shipped.TRANSLATION  # no such sensor: 64


# Each shipped file and the recipe step whose export it is (recipes/README.md).
LAST_STEPS = {
    shipped.TRANSLATION: "cnn_t/27_mid2_distance.yaml",
    shipped.REFINER: "cnn_t_refine/03_by_elevation.yaml",
    shipped.TRANSLATION_BY_RINGS[16]: "cnn_t16/01_from_cnn_t.yaml",
    shipped.TRANSLATION_BY_RINGS[32]: "cnn_t32/01_from_cnn_t.yaml",
    shipped.TRANSLATION_BY_RINGS[128]: "cnn_t128/01_from_cnn_t.yaml",
    shipped.ROTATION: "cnn_r/01_rotation.yaml",
    ROOT / "benchmarks/models/yaw_classifier.pt": "classifiers/03_yaw_sectors.yaml",
    ROOT / "benchmarks/models/roll_classifier.pt": "classifiers/05_roll.yaml",
    ROOT / "benchmarks/models/pitch_classifier.pt": "classifiers/07_pitch.yaml",
}


@pytest.mark.parametrize("path", list(LAST_STEPS), ids=lambda p: p.name)
def test_the_last_recipe_step_builds_the_shipped_network_and_encoder(path):
    from cnnslam.lidar.encoding import Encoder
    from cnnslam.nn.checkpoint import build_network, load_network
    from cnnslam.training import load_train_config
    from cnnslam.training.trainer import _net_config

    net, ckpt = load_network(path)
    cfg = load_train_config(ROOT / "recipes" / LAST_STEPS[path])
    enc = Encoder(ckpt.encoder["n_rings"], cfg.encoding.resolution_deg,
                  cfg.encoding.height_norm_m, cfg.encoding.min_depth_m)  # fmt: skip
    assert enc.settings.to_dict() == ckpt.encoder
    assert build_network(_net_config(cfg, enc)).config == net.config


CLASSIFIERS = {
    a: ROOT / "benchmarks" / "models" / f"{name}_classifier.pt"
    for a, name in (("x", "roll"), ("y", "pitch"), ("z", "yaw"))
}
SENSOR_HEIGHT_M = 1.73


def scene_frames(n: int, step_m: float, cols: int, rows: int = 64, seed: int = 0) -> np.ndarray:
    """n encoded frames [n, 3, rows, cols] (Sec. III-A channels: height / 3 m, log depth,
    intensity) of a sensor 1.73 m above flat ground driving step_m a frame between walls 8 m to
    each side, with end walls 60 m ahead of and 40 m behind the start. Built from numpy alone,
    so the input stays fixed whatever the encoder or simulator do. The walls' reflectance is
    striped along the world's x (seeded), so the stripes move with the drive."""
    rng = np.random.default_rng(seed)
    elev = np.radians(np.linspace(-24.9, 2.0, rows))[:, None]
    az = (np.arange(cols) + 0.5) * (2 * np.pi / cols) - np.pi
    s, c = np.abs(np.sin(az)), np.cos(az)
    texture = 0.2 + 0.6 * rng.random(cols)
    ground = np.where(elev < 0, SENSOR_HEIGHT_M / np.tan(-np.minimum(elev, -1e-3)), np.inf)
    out = np.empty((n, 3, rows, cols), np.float32)
    for k in range(n):
        x0 = k * step_m
        side = 8.0 / np.maximum(s, 1e-6)
        end = np.where(c > 0, (60.0 - x0) / np.maximum(c, 1e-6), (40.0 + x0) / np.maximum(-c, 1e-6))
        wall = np.minimum(side, end)[None, :]
        d = np.minimum(ground, wall)
        on_ground = ground <= wall
        out[k, 0] = np.where(on_ground, -SENSOR_HEIGHT_M, d * np.tan(elev)) / 3.0
        out[k, 1] = np.log(np.maximum(d, 1.0))
        stripes = 0.5 + 0.3 * np.sin(1.3 * (x0 + wall * c[None, :])) * texture[None, :]
        out[k, 2] = np.where(on_ground, 0.15, stripes)
    return out


def shipped_outputs() -> dict[str, np.ndarray]:
    """Every shipped model's outputs on scene_frames: CNN-t (batch, stream and mirror average),
    the refiner, CNN-R, and each classifier's candidate scores less their mean (what the
    softmax reads)."""
    from cnnslam.geometry import so3_log

    frames = scene_frames(4, 0.8, 360)
    out = {}
    t_model = TranslationModel.load(shipped.TRANSLATION, threads=1)
    out["t"], cov = t_model.predict(frames[1:])
    out["t_var"] = np.diag(cov)
    stream = [t_model.push(f) for f in frames]
    assert stream[0] is None
    out["t_push"] = np.concatenate([s[0] for s in stream[1:]])
    mirrored = TranslationModel.load(shipped.TRANSLATION, threads=1, mirror=True)
    out["t_mirror"] = mirrored.predict(frames[1:])[0]
    refiner = TranslationModel.load(shipped.REFINER, threads=1)
    assert refiner.warp_by_elevation  # read from the checkpoint's training config
    out["u"], cov = refiner.predict(frames[1:])
    out["u_var"] = np.diag(cov)
    r_model = RotationModel.load(shipped.ROTATION, threads=1)
    R, cov = r_model.predict(frames[2:])
    out["w"], out["w_var"] = so3_log(R), np.diag(cov)
    classifiers = ClassifierRotationModel.load(list(CLASSIFIERS.values()), threads=1)
    fine = torch.from_numpy(scene_frames(2, 0.8, 1800))
    cands = torch.stack([torch.roll(fine[1], s, dims=-1) for s in (-3, 0, 2, 5)])
    for axis, net in classifiers.nets.items():
        with torch.inference_mode():
            scores = net(fine[:1], cands[None])[0].double().numpy()
        out[f"scores_{axis}"] = scores - scores.mean()
    return out


RECORDED = {
    "t": [0.748788774, -0.00571632385, -0.00061583519],
    "t_var": [0.00180258176, 0.00024583918, 7.37898141e-05],
    "t_push": [
        1.0506959, 0.00231742859, 0.0110418797,
        0.83815062, -0.0055949688, 0.00619518757,
        0.748787761, -0.00571656227, -0.00061583519,
    ],
    "t_mirror": [0.747957766, 0.000402450562, -0.00160571933],
    "u": [0.137482882, 0.00569844246, -0.00418817997],
    "u_var": [0.00086185857, 0.000171561222, 0.000101069779],
    "w": [0.000606661847, 0.000155897911, -0.000536103684],
    "w_var": [1.02024997e-06, 1.29132538e-06, 4.12775693e-06],
    "scores_x": [-2.93237305, 12.8776855, 0.325439453, -10.270752],
    "scores_y": [-1.46960449, 11.5919189, 0.722290039, -10.8446045],
    "scores_z": [-2.82504272, 7.74295044, 1.37405396, -6.29196167],
}  # fmt: skip
# Absolute tolerances beside rtol 1e-4: m, m^2, rad, rad^2, and the classifiers' float32 scores
# (differences of sums near -6000, so a few ulps of those).
ATOL = {"t": 1e-5, "u": 1e-5, "w": 1e-6, "var": 1e-8, "w_var": 1e-10, "scores": 5e-3}


def _atol(key: str) -> float:
    if key == "w_var":
        return ATOL["w_var"]
    if key.endswith("_var"):
        return ATOL["var"]
    return ATOL[key.split("_")[0]]


def test_shipped_models_give_their_recorded_outputs():
    got = shipped_outputs()
    assert set(got) == set(RECORDED)
    for key, value in got.items():
        np.testing.assert_allclose(value, RECORDED[key], rtol=1e-4, atol=_atol(key), err_msg=key)


@pytest.mark.parametrize("rings", sorted(shipped.TRANSLATION_BY_RINGS))
@pytest.mark.parametrize("step_m", [0.4, 1.6])
def test_shipped_model_reads_the_speed_of_a_simulated_drive(step_m, rings):
    """Known answer: a straight urban drive (a world seed no training drive used) at 4 or
    16 m/s, seen by a sensor of each beam count; its shipped CNN-t must find the 0.4 / 1.6 m
    between sweeps to within 25 %, which no constant guess can do for both."""
    T = np.tile(np.eye(4), (40, 1, 1))
    T[:, 0, 3], T[:, 2, 3] = step_m * np.arange(40), 1.73
    scans = _drive(T, seed=424242, sensor=SENSOR_OF_RINGS[rings])
    t_model = TranslationModel.load(shipped.translation_for(rings), threads=1)
    assert t_model.encoder().n_rings == rings
    enc = t_model.encoder()
    rng = np.random.default_rng(0)
    pred = []
    for t0 in (1.0, 2.0, 3.0):
        times = t0 + 0.1 * np.arange(t_model.n_previous + 1)  # N previous frames, then current
        frames = np.stack([enc.encode_scan(scans(t, rng)) for t in times])
        t, cov = t_model.predict(frames)
        assert cov.shape == (3, 3) and np.all(np.linalg.eigvalsh(cov) > 0)
        pred.append(t[0])
    assert abs(np.mean(pred) / step_m - 1.0) < 0.25, pred


@pytest.mark.parametrize("error_m", [-0.15, 0.15])
def test_shipped_refiner_takes_back_most_of_an_error_in_the_first_estimate(error_m):
    """Known answer: a straight urban drive at 10 m/s (a world seed no training drive used),
    the older frames warped by a forward step 0.15 m too short or too long; the refined step
    must be at least twice as close to the true 1.0 m as the estimate it was given."""
    from cnnslam.nn.models import refine_translations

    T = np.tile(np.eye(4), (40, 1, 1))
    T[:, 0, 3], T[:, 2, 3] = np.arange(40), 1.73
    scans = _drive(T, seed=434343)
    refiner = TranslationModel.load(shipped.REFINER, threads=1)
    enc = refiner.encoder()
    rng = np.random.default_rng(1)
    errors = []
    for t0 in (1.0, 2.0, 3.0):
        times = t0 + 0.1 * np.arange(refiner.n_previous + 1)
        frames = np.stack([enc.encode_scan(scans(t, rng)) for t in times])
        steps = np.tile(np.eye(4), (len(times), 1, 1))
        steps[1:, 0, 3] = 1.0 + error_m
        refined = refine_translations(refiner, frames, steps)
        errors.append(refined[-1, 0, 3] - 1.0)
    assert abs(np.mean(errors)) < abs(error_m) / 2, errors


@pytest.mark.parametrize("yaw_deg", [-2.0, 1.0])
def test_shipped_rotation_model_reads_the_turn_of_a_simulated_drive(yaw_deg):
    """Known answer: an urban drive at 1 m a sweep turning right by 2 or left by 1 deg a sweep
    (20 / 10 deg/s; a world seed no training drive used); the shipped CNN-R must find the yaw to
    within 25 %, with a proper rotation and covariance."""
    from cnnslam.geometry import make_pose, rot_z, so3_log

    T = [make_pose(t=[0.0, 0.0, 1.73])]
    for _ in range(39):
        T.append(T[-1] @ make_pose(rot_z(np.radians(yaw_deg)), [1.0, 0.0, 0.0]))
    scans = _drive(np.stack(T), seed=434343)
    r_model = RotationModel.load(shipped.ROTATION, threads=1)
    enc = r_model.encoder()
    rng = np.random.default_rng(0)
    yaws = []
    for t0 in (1.0, 2.0, 3.0):
        pair = np.stack([enc.encode_scan(scans(t, rng)) for t in (t0, t0 + 0.1)])
        R, R_cov = r_model.predict(pair)
        assert np.allclose(R @ R.T, np.eye(3), atol=1e-6) and np.all(np.diag(R_cov) > 0)
        yaws.append(np.degrees(so3_log(R)[2]))
    assert abs(np.mean(yaws) / yaw_deg - 1.0) < 0.25, yaws


def test_demo_runs_end_to_end(tmp_path):
    from cnnslam.demo import run_demo

    summary = run_demo(tmp_path, seconds=3.0)
    assert summary.scans == 30 and summary.rotation_source == {"imu": 29}
    for name in (
        "map.ply",
        "poses_kitti.txt",
        "poses_tum.txt",
        "summary.json",
        "config.yaml",
        "map_topview.png",
        "demo.mcap",
        "demo.gt_kitti.txt",
    ):
        assert (tmp_path / name).is_file(), name
    data = json.loads((tmp_path / "summary.json").read_text())
    assert data["evaluation"]["gt_distance_m"] >= 0.0 and data["map_points"] > 10_000


def test_a_16_beam_log_is_mapped_by_the_16_beam_cnn_t(tmp_path):
    """CNN + IMU alone (no registration) on a VLP-16 drive: every step that moved takes its
    translation from the shipped 16-beam CNN-t (the 64-beam refiner left out), the path
    within 10 % of the truth."""
    from cnnslam.config import load_config
    from cnnslam.pipeline import Mapper
    from cnnslam.simulation import simulate_log

    log = tmp_path / "v16.mcap"
    simulate_log(log, world="urban", sensor="vlp16", seconds=5.0, seed=77)
    cfg = load_config(None, {
        "odometry": {"registration": False}, "loops": {"enabled": False},
        "output": {"write_map": False, "write_picture": False},
    })  # fmt: skip
    summary = Mapper(cfg, log, tmp_path / "out").run()
    # every step that moved (the drive starts at rest, where the pose is held)
    assert summary.translation_source == "CNN-t" and summary.cnn_steps > 0.6 * summary.scans
    assert not any("beam" in w["message"] for w in summary.warnings), summary.warnings
    gt = np.loadtxt(tmp_path / "v16.gt_kitti.txt").reshape(-1, 3, 4)[:, :, 3]
    truth = np.linalg.norm(np.diff(gt, axis=0), axis=1).sum()
    assert abs(summary.distance_m / truth - 1.0) < 0.10, (summary.distance_m, truth)
