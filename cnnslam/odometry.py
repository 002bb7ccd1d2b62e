# SPDX-License-Identifier: MIT
"""Per-scan odometry: the CNN + IMU motion model (paper Sec. III-IV), refined by scan-to-map
registration, handed to the pose graph as factors."""

from __future__ import annotations

import contextlib
import logging
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cnnslam.errors import CheckpointError
from cnnslam.geometry import inv_pose, make_pose, rigid, so3_exp, so3_log
from cnnslam.mapping import deskew
from cnnslam.nn import shipped
from cnnslam.types import Scan

log = logging.getLogger(__name__)

MOVING_START_M = 0.1  # a first step longer than this did not stand still
TRAIN_ONE = " or --model, or train one with `cnnslam train` (recipes/README.md)"


@dataclass
class Step:
    """What the odometry made of one scan."""

    index: int
    pose: np.ndarray  # (4, 4) the scan in the world (first scan's) frame, before optimisation
    motion: np.ndarray | None  # (4, 4) the scan in the previous one's frame; None for the first
    rotation_source: str | None  # "imu", "network", "classifier", "constant-velocity"
    registered: bool  # the registration was accepted and entered the graph


class Odometry:
    """One step per scan, like kiss-icp's register_frame: encode, predict the motion with the
    CNN-t and the IMU, register the de-skewed scan against the local map from that prediction,
    and hand the factors to the graph."""

    def __init__(
        self,
        graph,
        translation,
        rotations,
        registration=None,
        refiner=None,
        use_gravity: bool = True,
        gravity_sigma_rad: float = 0.05,
        imu_preintegration: bool = False,
        translation_sigma_floor_m: float = 0.01,
        fallback_sigma_m: float = 0.5,
        warn: Callable[[str], None] = log.warning,
        timer=None,
    ) -> None:
        self.graph = graph
        self.translation = translation  # TranslationModel, or None: constant velocity
        self.encoder = translation.encoder() if translation is not None else None
        self.rotations = rotations  # RotationSource
        self.registration = registration
        self.refiner = refiner
        self.use_gravity = use_gravity
        self.gravity_sigma_rad = gravity_sigma_rad
        self.imu_preintegration = imu_preintegration
        self.t_floor_m2 = translation_sigma_floor_m**2
        self.fallback_cov = np.eye(3) * fallback_sigma_m**2
        self.warn = warn
        self.timer = timer or (lambda stage: contextlib.nullcontext())
        self.pose = np.eye(4)
        self.stamps_ns: list[int] = []
        self.registered = 0  # steps whose registration entered the graph
        self.degenerate = 0  # of those, steps where the geometry left a direction open
        self._motion = np.eye(4)  # the last step's motion, for constant velocity
        self._last_dt_s = 0.1  # its duration
        self._period_s: float | None = None  # the shortest step: one sweep
        self._cnn_step = False  # the CNN-t gave this step's translation
        self._steps: deque[np.ndarray] = deque(maxlen=refiner.n_previous if refiner else 1)
        self._g_world = np.array([0.0, 0.0, -1.0])

    def step(self, scan: Scan) -> Step:
        """The scan's pose, its factors added to the graph."""
        i = len(self.stamps_ns)
        with self.timer("encode"):  # paper Sec. III-A
            image = self.encoder.encode_scan(scan) if self.encoder is not None else None
        self.rotations.observe(scan, image)
        if i == 0:
            return self._first(scan, image)
        dt_s = max((scan.stamp_ns - self.stamps_ns[-1]) * 1e-9, 1e-3)
        # Predict: CNN-t translation (Sec. III-B), rotation from the IMU or the networks
        with self.timer("cnn"):
            t, t_cov = self._translation(image, dt_s)
        with self.timer("rotation"):
            R, R_cov, source = self.rotations.between(self.stamps_ns[-1], scan.stamp_ns)
        if self.refiner is not None and self._cnn_step:
            self._steps.append(make_pose(R, t))
            if self.registration is None:  # registered steps refine only where geometry fails
                with self.timer("refine"):
                    t = self._refined(t)
        prediction = make_pose(R, t)
        guess = self.pose @ prediction
        # Register: the sweep de-skewed by the prediction, against the local map
        registered = None
        if self.registration is not None:
            with self.timer("register"):
                xyz = scan.xyz
                if scan.point_time is not None:
                    xyz = deskew(xyz, scan.point_time, prediction, scan_period_s=dt_s)
                registered = self.registration.register(xyz, guess)
            if registered is None and self.registration.last_rejection:
                self.warn(f"registration rejected ({self.registration.last_rejection})")
            if (registered is None or registered.degenerate) and self._steps and self._cnn_step:
                with self.timer("refine"):  # the CNN-t holds this step: its best reading
                    t = self._refined(t)
                prediction = make_pose(R, t)
        # Factors: CNN-t, rotation, registration, gravity (and the full IMU when asked)
        with self.timer("graph"):
            motion = prediction
            if registered is not None:
                measured = rigid(inv_pose(self.pose) @ registered.T)
                if i == 1 and self.rotations.moving_start(measured, scan.stamp_ns):
                    R, R_cov, _ = self.rotations.between(self.stamps_ns[-1], scan.stamp_ns)
                    prediction = make_pose(R, t)
                motion = fuse(measured, registered.information, prediction, R_cov, t_cov)
            T = rigid(self.pose @ motion)
            self.graph.add_pose(i, T)
            self.graph.add_rotation(i - 1, i, R, R_cov)
            self.graph.add_translation(i - 1, i, t, t_cov)
            if registered is not None:
                self.graph.add_relative(i - 1, i, measured, registered.information)
                self.registered += 1
                self.degenerate += registered.degenerate > 0
            self._add_imu_factors(i, scan.stamp_ns, motion[:3, 3] / dt_s)
        if self.registration is not None:
            with self.timer("register"):
                self.registration.update(T)
        if self.refiner is not None and self._steps:
            self._steps[-1] = motion  # the older frames are warped by the best motion known
        self.pose, self._motion, self._last_dt_s = T, motion, dt_s
        self.stamps_ns.append(scan.stamp_ns)
        return Step(i, T, motion, source, registered is not None)

    # -- the parts of a step -------------------------------------------------------------------

    def _first(self, scan: Scan, image) -> Step:
        if self.translation is not None:
            self.translation.push(image)  # the first frame of the CNN's stream
        self.graph.add_pose(0, np.eye(4))  # anchored by the graph's prior
        if self.registration is not None:
            self.registration.register(scan.xyz, np.eye(4))
            self.registration.update(np.eye(4))
        self.stamps_ns.append(scan.stamp_ns)
        return Step(0, np.eye(4), None, None, False)

    def _translation(self, image, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
        """CNN-t's translation and covariance (its sigma floored); constant velocity without
        a CNN-t, and over a gap of missing sweeps, which the CNN-t never saw in training."""
        out = self.translation.push(image) if self.translation is not None else None
        gap = self._period_s is not None and dt_s > 1.5 * self._period_s
        if self._period_s is None or dt_s < self._period_s:
            self._period_s = dt_s
        self._cnn_step = out is not None and not gap
        if self._cnn_step:
            return out[0], floored(out[1], self.t_floor_m2)
        if gap and out is not None:
            self.warn("sweeps missing from the log: translation prior from constant velocity")
        scale = dt_s / self._last_dt_s
        return self._motion[:3, 3] * scale, self.fallback_cov * max(scale, 1.0) ** 2

    def _refined(self, t: np.ndarray) -> np.ndarray:
        """The newest step's translation refined on the older frames warped by the estimates
        (the refining CNN-t); the first N - 1 steps keep the first pass's."""
        from cnnslam.nn.models import refine_translations

        n = self.refiner.n_previous
        frames = self.rotations.recent_images(n + 1)
        if len(self._steps) < n or len(frames) < n + 1:
            return t
        steps = np.concatenate([np.eye(4)[None], np.stack(self._steps)])
        return refine_translations(self.refiner, np.stack(frames), steps)[-1][:3, 3].copy()

    def _add_imu_factors(self, i: int, stamp_ns: int, velocity_m_s: np.ndarray) -> None:
        """Roll/pitch from the accelerometer (the world is the first scan's frame, whose measured
        gravity is the reference; the step's velocity removes the centripetal term of turns),
        and in full-IMU mode a preintegrated ImuFactor."""
        imu = self.rotations.imu
        if imu is None:
            return
        t0 = self.stamps_ns[-1]
        if self.use_gravity:
            todo = ((0, self.stamps_ns[0]), (i, stamp_ns)) if i == 1 else ((i, stamp_ns),)
            for k, stamp in todo:
                g = imu.gravity(stamp, velocity_m_s=velocity_m_s)
                if k == 0:
                    self._g_world = g if g is not None else np.array([0.0, 0.0, -1.0])
                    imu.g_world = self._g_world
                if g is not None:
                    self.graph.add_gravity(
                        k, g, self.gravity_sigma_rad, g_dir_in_world=self._g_world
                    )
        if self.imu_preintegration and imu.between(t0, stamp_ns) is not None:
            # A gyro bias from the first second means the platform stood still then.
            still = i == 1 and imu.bias is not None
            self.graph.add_imu_preintegrated(i - 1, i, imu.preintegrated(t0, stamp_ns), still)


def floored(cov: np.ndarray, floor_var: float) -> np.ndarray:
    """A covariance whose variance along every direction is at least floor_var."""
    w, V = np.linalg.eigh(0.5 * (cov + cov.T))
    return (V * np.maximum(w, floor_var)) @ V.T


def fuse(
    measured: np.ndarray,
    information: np.ndarray,
    prediction: np.ndarray,
    R_cov: np.ndarray,
    t_cov: np.ndarray,
) -> np.ndarray:
    """The step that best agrees with a registration (information 6x6, rotation then
    translation, right perturbation) and the CNN + IMU prediction: along directions where the
    registration is blind (a tunnel's axis) the prediction holds, elsewhere the registration."""
    # The prediction's covariance in the tangent space at its own pose (translation seen from
    # the step's end, as the right perturbation moves it).
    R = prediction[:3, :3]
    P = np.zeros((6, 6))
    P[:3, :3] = R_cov
    P[3:, 3:] = R.T @ t_cov @ R
    delta = inv_pose(measured) @ prediction
    x_pred = np.concatenate([so3_log(delta[:3, :3]), delta[:3, 3]])
    P_inv = np.linalg.inv(P)
    x = np.linalg.solve(information + P_inv, P_inv @ x_pred)
    return rigid(measured @ make_pose(so3_exp(x[:3]), x[3:]))


class RotationSource:
    """The rotation of each step: the IMU where it covers the step, otherwise CNN-R (or the
    classifiers of Sec. III-C), otherwise the last step's (constant velocity)."""

    def __init__(self, imu=None, networks=None, warn: Callable[[str], None] = log.warning):
        self.imu = imu  # imu.ImuRotations or None
        self.networks = networks  # NetworkRotations or None
        self.warn = warn
        self.counts: dict[str, int] = {}
        self._images: deque = deque(maxlen=8)
        self._scans: deque[Scan] = deque(maxlen=2)
        self._last = (np.eye(3), np.eye(3) * 0.05**2)

    def observe(self, scan: Scan, image) -> None:
        """The newest scan and its matrix (the networks read the recent ones)."""
        self._scans.append(scan)
        if image is not None:
            self._images.append(image)

    def recent_images(self, n: int) -> list:
        return list(self._images)[-n:]

    def between(self, t0_ns: int, t1_ns: int) -> tuple[np.ndarray, np.ndarray, str]:
        if self.imu is not None:
            result = self.imu.between(t0_ns, t1_ns)
            if result is not None:
                return (*result, self._count("imu"))
            self.warn("IMU gap: rotation of the step from the rotation network")
        if self.networks is not None and self._images:
            R, cov, source = self.networks.rotation(list(self._images), self._scans)
            self._last = (R, cov)
            return R, cov, self._count(source)
        return (*self._last, self._count("constant-velocity"))

    def moving_start(self, first_step: np.ndarray, stamp_ns: int) -> bool:
        """The first step moved (registration says so): the quiet IMU of the first second was a
        steady drive, not a stop, and the rate it read is no gyro bias; forget it (True)."""
        if self.imu is None or self.imu.bias is None:
            return False
        if np.linalg.norm(first_step[:3, 3]) < MOVING_START_M:
            return False
        self.warn("the log starts moving: no gyro bias from its first second")
        self.imu.bias = None
        self.counts["imu"] -= 1  # the step's rotation is taken again
        return True

    def _count(self, source: str) -> str:
        self.counts[source] = self.counts.get(source, 0) + 1
        return source


class NetworkRotations:
    """CNN-R, or the roll/pitch/yaw classifiers (Sec. III-C), each loaded on first need."""

    def __init__(self, rotation_checkpoint=None, classifiers=(), threads: int = 1) -> None:
        self.rotation_checkpoint = rotation_checkpoint
        self.classifiers = list(classifiers)
        self.threads = threads
        self._cnn_r = None
        self._classifier = None

    def rotation(self, images: list, scans) -> tuple[np.ndarray, np.ndarray, str]:
        if not self.classifiers or len(scans) < 2:
            return (*self._network(images), "network")
        if self._classifier is None:
            self._classifier = classifier_rotation_model(self.classifiers, self.threads)
        prev, scan = scans[-2], scans[-1]
        c = self._classifier
        probs = c.axis_probabilities(
            c.encoder().encode_scan(prev), scan.xyz, scan.intensity, scan.ring
        )
        if len(probs) == 3:
            return (*c.estimate(probs), "classifier")
        return (*c.estimate_with(probs, *self._network(images)), "classifier")

    def _network(self, images: list):
        if self._cnn_r is None:
            self._cnn_r = rotation_model(self.rotation_checkpoint, self.threads)
        n1 = self._cnn_r.n_previous + 1
        frames = images[-n1:]
        frames = [frames[0]] * (n1 - len(frames)) + frames  # warm-up: repeat the oldest
        return self._cnn_r.predict(np.stack(frames))


# -- models of the config ----------------------------------------------------------------------


def _checkpoint(path, default: Path, what: str, key: str, fix: str = TRAIN_ONE) -> Path:
    """The configured checkpoint, or the shipped one; a CheckpointError naming the config key."""
    p = Path(path) if path else default
    if not p.is_file():
        raise CheckpointError(f"{p}: no {what} model there (set {key}{fix})")
    return p


def translation_model(cfg):
    """The CNN-t of a ModelConfig, or the shipped one."""
    from cnnslam.nn.models import TranslationModel

    path = _checkpoint(cfg.checkpoint, shipped.TRANSLATION, "translation", "model.checkpoint")
    return TranslationModel.load(path, threads=cfg.threads, mirror=cfg.mirror_average)


def translation_refiner(cfg, first):
    """The refining CNN-t of a ModelConfig (None when model.refine is off); it must encode the
    scans as the first pass does, since it reads the same matrices warped."""
    from cnnslam.nn.models import TranslationModel

    if not cfg.refine:
        return None
    off = ", or model.refine: false"
    path = _checkpoint(
        cfg.refine_checkpoint,
        shipped.REFINER,
        "refining translation",
        "model.refine_checkpoint",
        off,
    )
    refiner = TranslationModel.load(path, threads=cfg.threads)
    if refiner.settings != first.settings:
        raise CheckpointError(
            f"{path}: the refining model encodes {refiner.settings.to_dict()}, the translation "
            f"model {first.settings.to_dict()} (set model.refine_checkpoint to a refiner of "
            f"that encoding{off})"
        )
    return refiner


def rotation_model(path, threads: int = 1):
    """CNN-R of the given checkpoint, or the shipped one (for logs without IMU)."""
    from cnnslam.nn.models import RotationModel

    p = _checkpoint(path, shipped.ROTATION, "rotation", "model.rotation_checkpoint")
    return RotationModel.load(p, threads=threads)


def classifier_rotation_model(paths: list, threads: int = 1):
    """The rotation classifiers, one checkpoint per axis."""
    from cnnslam.nn.models import ClassifierRotationModel

    missing = [p for p in paths if not Path(p).is_file()]
    if missing:
        raise CheckpointError(f"{missing[0]}: no classifier there (model.rotation_classifiers)")
    return ClassifierRotationModel.load(paths, threads=threads)


def registration(cfg):
    """The Registration of a RegistrationConfig."""
    from cnnslam.registration import Registration

    return Registration(
        downsample_m=cfg.downsample_m,
        map_voxel_m=cfg.map_voxel_m,
        map_horizon_scans=cfg.map_horizon_scans,
        min_range_m=cfg.min_range_m,
        max_range_m=cfg.max_range_m,
        max_correspondence_m=cfg.max_correspondence_m,
        max_iterations=cfg.max_iterations,
        num_neighbors=cfg.num_neighbors,
        min_inlier_fraction=cfg.min_inlier_fraction,
        max_jump_m=cfg.max_jump_m,
        max_jump_deg=cfg.max_jump_deg,
        information_scale=cfg.information_scale,
        degeneracy_ratio=cfg.degeneracy_ratio,
        num_threads=cfg.threads,
    )
