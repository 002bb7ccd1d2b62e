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
# Along a direction the geometry cannot see, the CNN-t reads ~0.1 m a sweep while standing:
# below this it does not contradict an IMU that felt no start.
STILL_BLIND_STEP_M = 0.3
STILL_SIGMA_M, STILL_SIGMA_RAD = 1e-3, 1e-4  # the zero-motion factor of a step at rest
TRAIN_ONE = " or --model, or train one with `cnnslam train` (recipes/README.md)"


@dataclass
class Step:
    """What the odometry made of one scan."""

    index: int
    pose: np.ndarray  # (4, 4) the scan in the world (first scan's) frame, before optimisation
    motion: np.ndarray | None  # (4, 4) the scan in the previous one's frame; None for the first
    rotation_source: str | None  # "imu", "network", "classifier", "registration", ...
    registered: bool  # the registration was accepted and entered the graph


@dataclass
class _Prediction:
    """A step's predicted motion and where its parts came from."""

    R: np.ndarray
    R_cov: np.ndarray
    rotation_source: str
    t: np.ndarray
    t_cov: np.ndarray
    cnn: bool  # the CNN-t gave t (else constant velocity)
    asked: bool  # the networks were asked (they run only where registration needs them)

    @property
    def T(self) -> np.ndarray:
        return make_pose(self.R, self.t)


class OnDemand:
    """A model loaded on its first use: torch and the checkpoints take seconds, and a log whose
    registration fixes every step never needs them."""

    def __init__(self, load: Callable[[], object]) -> None:
        self._load = load
        self._loaded = False
        self._value = None

    def get(self):
        if not self._loaded:
            self._value, self._loaded = self._load(), True
        return self._value


class RecentFrames:
    """The last scans and their range images, each encoded on first need."""

    def __init__(self, timer, maxlen: int = 8) -> None:
        self.encoder = None  # the CNN-t's, once it is loaded
        self.timer = timer
        self._items: deque[list] = deque(maxlen=maxlen)  # [scan, image or None]

    def append(self, scan: Scan) -> None:
        self._items.append([scan, None])

    def scans(self, n: int) -> list[Scan]:
        return [it[0] for it in list(self._items)[-n:]]

    def images(self, n: int) -> list:
        """The range images of the last n scans, oldest first ([] without an encoder)."""
        if self.encoder is None:
            return []
        items = list(self._items)[-n:]
        with self.timer("encode"):  # paper Sec. III-A
            for it in items:
                if it[1] is None:
                    it[1] = self.encoder.encode_scan(it[0])
        return [it[1] for it in items]


class Odometry:
    """One step per scan, like kiss-icp's register_frame: predict the motion (IMU rotation,
    constant velocity), register the de-skewed scan against the local map from it, ask the
    CNN-t where the registration cannot fix the step (a blind direction, a rejected result; every
    step without registration), and hand the factors to the graph."""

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
        # TranslationModel and refiner, or OnDemand loaders of them; None: constant velocity
        self._translation = translation if isinstance(translation, OnDemand) else None
        self._refiner = refiner if isinstance(refiner, OnDemand) else None
        self.translation = None if self._translation else translation
        self.refiner = None if self._refiner else refiner
        self.rotations = rotations  # RotationSource
        self.registration = registration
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
        self.cnn_steps = 0  # steps whose translation the CNN-t gave
        self._motion = np.eye(4)  # the last step's motion, for constant velocity
        self._last_dt_s = 0.1  # its duration
        self._period_s: float | None = None  # the shortest step: one sweep
        self._recent = RecentFrames(self.timer)
        self._motions: deque[np.ndarray] = deque(maxlen=8)  # the last steps' final motions
        self._pushed: int | None = None  # the last scan the CNN-t's stream was given
        self._g_world = np.array([0.0, 0.0, -1.0])
        self._rest = False  # at rest since the start of the log
        self._first_points: Scan | None = None  # scan 0, until the first step can de-skew it
        self._ahead: tuple[int, _Prediction] | None = None  # the next scan's, prepare_next()
        if self.translation is not None:
            self._recent.encoder = self.translation.encoder()

    def step(self, scan: Scan, points: Scan | None = None) -> Step:
        """The scan's pose, its factors added to the graph. points: the scan thinned for the
        registration (pipeline.thin), by default all of it."""
        i = len(self.stamps_ns)
        self._recent.append(scan)
        points = scan if points is None else points
        if i == 0:
            return self._first(points)
        dt_s = self._step_s(scan.stamp_ns)
        gap = self._gap(dt_s)
        ahead, self._ahead = self._ahead, None
        if ahead is not None and ahead[0] != scan.stamp_ns:
            ahead = None
        # Predict: IMU rotation and constant velocity; the networks where the registration
        # cannot fix the step (CNN-t, Sec. III-B), on every step without registration
        if ahead is not None:
            pred = ahead[1]  # made by prepare_next, the scan's sweep prepared with it
        else:
            pred = self._predict(scan.stamp_ns, dt_s, gap, ask=self.registration is None)
        # Register: the sweep de-skewed by the prediction, against the local map
        registered = None
        if self.registration is not None:
            with self.timer("register"):
                if ahead is not None:
                    weak = self.registration.prepared()
                else:
                    weak = self.registration.prepare(self._deskewed(points, pred.T, dt_s))
            # A scan with too few points is neither registered nor read by the CNN-t (its
            # range image is as empty): the IMU and constant velocity carry the step
            sparse = bool(self.registration.sparse)
            if weak and not sparse:  # a blind direction (a tunnel's axis): the CNN-t holds it
                pred = self._predict(scan.stamp_ns, dt_s, gap, ask=True)
            with self.timer("register"):
                registered = self.registration.align(self.pose @ pred.T)
            if registered is None and not pred.asked and not sparse:
                # again, from the CNN-t's guess
                pred = self._predict(scan.stamp_ns, dt_s, gap, ask=True)
                if pred.cnn:
                    with self.timer("register"):
                        registered = self.registration.align(self.pose @ pred.T)
            if registered is None and self.registration.last_rejection:
                self.warn(f"registration rejected ({self.registration.last_rejection})")
        # Factors: rotation, CNN-t, registration, gravity (and the full IMU when asked)
        with self.timer("graph"):
            motion = pred.T
            still = self._at_rest(i, scan.stamp_ns, pred, registered)
            if still:  # zero velocity: the pose is held, the CNN-t's reading of noise dropped
                motion = np.eye(4)
            elif registered is not None:
                measured = rigid(inv_pose(self.pose) @ registered.T)
                if i == 1 and self.rotations.moving_start(measured, scan.stamp_ns):
                    pred.R, pred.R_cov, _ = self.rotations.between(
                        self.stamps_ns[-1], scan.stamp_ns
                    )
                motion = fuse(measured, registered.information, pred.T, pred.R_cov, pred.t_cov)
            T = rigid(self.pose @ motion)
            self.graph.add_pose(i, T)
            if still:
                registered, pred.cnn = None, False
                info = np.diag([STILL_SIGMA_RAD**-2] * 3 + [STILL_SIGMA_M**-2] * 3)
                self.graph.add_relative(i - 1, i, np.eye(4), info)
            source = pred.rotation_source
            if registered is not None and source == "constant-velocity":
                source = "registration"  # no rotation was measured: the registration's holds
            else:
                # With velocity states the IMU's rotations go in Gaussian (a kernel at their
                # 1e-5 rad lets the attitude slip and gravity leak into the velocity); without,
                # robust, so that a loop can still bend back an uncorrected gyro drift.
                gaussian = source == "imu" and self.imu_preintegration
                self.graph.add_rotation(i - 1, i, pred.R, pred.R_cov, robust=not gaussian)
            # Along the geometry's blind directions the preintegrated IMU, whose velocity
            # carries through, replaces the CNN-t (a tunnel to 0.30 %, the CNN-t 2.99 %).
            imu_holds = self.imu_preintegration and registered is not None and registered.degenerate
            if (pred.cnn or (registered is None and not still)) and not imu_holds:
                self.graph.add_translation(i - 1, i, pred.t, pred.t_cov)
            if registered is not None:
                self.graph.add_relative(i - 1, i, measured, registered.information)
                self.registered += 1
                self.degenerate += registered.degenerate > 0
            self._add_imu_factors(i, scan.stamp_ns, motion[:3, 3] / dt_s)
        if self.registration is not None:
            with self.timer("register"):
                if i == 1 and self._first_points is not None:
                    # Scans 0 and 1 were de-skewed by no motion (none was known yet): a car
                    # already moving at 9 m/s left them up to a metre out, and step 2 0.2 m
                    # wrong. Now that the step is known, both go into the map straight.
                    self.registration.restart(
                        self._deskewed(self._first_points, motion, dt_s),
                        self._deskewed(points, motion, dt_s),
                    )
                self.registration.update(T)
        self._first_points = None
        self.rotations.count(source, motion[:3, :3])
        self.cnn_steps += pred.cnn
        self._motions.append(motion)
        self.pose, self._motion, self._last_dt_s = T, motion, dt_s
        self.stamps_ns.append(scan.stamp_ns)
        return Step(i, T, motion, source, registered is not None)

    def prepare_next(self, scan: Scan, points: Scan | None = None) -> None:
        """Hand the next scan's sweep to the registration now, de-skewed by the prediction its
        step will make (IMU rotation, constant velocity: nothing of it is left to this step),
        so that a registration process preprocesses it while the graph takes this step."""
        if self.registration is None or len(self.stamps_ns) < 2:
            return  # the first steps de-skew with what they learn themselves
        points = scan if points is None else points
        dt_s = self._step_s(scan.stamp_ns)
        pred = self._predict(scan.stamp_ns, dt_s, self._gap(dt_s), ask=False)
        with self.timer("register"):
            self.registration.post_prepare(self._deskewed(points, pred.T, dt_s))
        self._ahead = (scan.stamp_ns, pred)

    # -- the parts of a step -------------------------------------------------------------------

    def _first(self, points: Scan) -> Step:
        self.graph.add_pose(0, np.eye(4))  # anchored by the graph's prior
        if self.registration is not None:
            self.registration.register(points.xyz, np.eye(4))
            self.registration.update(np.eye(4))
            self._first_points = points
        self.stamps_ns.append(points.stamp_ns)
        return Step(0, np.eye(4), None, None, False)

    def _at_rest(self, i: int, stamp_ns: int, pred: _Prediction, registered) -> bool:
        """The log started at rest (the IMU read a gyro bias there), and since then the IMU
        felt no start and the geometry saw no step (along its blind directions: the CNN-t read
        less than a standing CNN-t's noise, STILL_BLIND_STEP_M)."""
        imu = self.rotations.imu
        if i == 1:
            self._rest = imu is not None and imu.bias is not None
        if not self._rest:
            return False
        if registered is None:
            seen, blind = np.zeros(3), pred.t if pred.cnn else np.zeros(3)
        else:
            t = rigid(inv_pose(self.pose) @ registered.T)[:3, 3]
            W = registered.weak if registered.degenerate else np.zeros((3, 0))
            seen = t - W @ (W.T @ t)
            blind = W @ (W.T @ pred.t) if pred.cnn else np.zeros(3)
        self._rest = (
            np.linalg.norm(seen) < MOVING_START_M
            and np.linalg.norm(blind) < STILL_BLIND_STEP_M
            and imu.still(self.stamps_ns[-1], stamp_ns)
        )
        return self._rest

    def _step_s(self, stamp_ns: int) -> float:
        """Seconds from the last scan to the one at stamp_ns (1 ms at least)."""
        return max((stamp_ns - self.stamps_ns[-1]) * 1e-9, 1e-3)

    def _gap(self, dt_s: float) -> bool:
        """Sweeps are missing before this scan (the step is longer than 1.5 sweeps)."""
        gap = self._period_s is not None and dt_s > 1.5 * self._period_s
        if self._period_s is None or dt_s < self._period_s:
            self._period_s = dt_s
        return gap

    def _deskewed(self, points: Scan, prediction: np.ndarray, dt_s: float) -> np.ndarray:
        if points.point_time is None:
            return points.xyz
        return deskew(points.xyz, points.point_time, prediction, scan_period_s=dt_s)

    def _predict(self, stamp_ns: int, dt_s: float, gap: bool, ask: bool) -> _Prediction:
        """The step's motion: rotation from the IMU (or, asked, the networks), translation
        from the CNN-t when asked (refined where a refiner is loaded), else constant velocity;
        the CNN-t never takes a gap of missing sweeps, which it never saw in training."""
        if ask:
            self._models()
        recent = self._recent if ask else None
        with self.timer("rotation"):
            R, R_cov, source = self.rotations.between(self.stamps_ns[-1], stamp_ns, recent)
        scale = dt_s / self._last_dt_s
        t, t_cov = self._motion[:3, 3] * scale, self.fallback_cov * max(scale, 1.0) ** 2
        out = self._cnn_translation() if ask and not gap else None
        if ask and gap and self.translation is not None:
            self.warn("sweeps missing from the log: translation prior from constant velocity")
        if out is None:
            return _Prediction(R, R_cov, source, t, t_cov, False, ask)
        t, t_cov = out[0], floored(out[1], self.t_floor_m2)
        if self.refiner is not None:
            with self.timer("refine"):
                t = self._refined(R, t)
        return _Prediction(R, R_cov, source, t, t_cov, True, ask)

    def _models(self) -> None:
        """The CNN-t and the refiner, loaded on first need (None: constant velocity)."""
        if self._translation is None:
            return
        self.translation, self._translation = self._translation.get(), None
        self.refiner = self._refiner.get() if self._refiner is not None else None
        self._refiner = None
        if self.translation is not None:
            self._recent.encoder = self.translation.encoder()

    def _cnn_translation(self) -> tuple[np.ndarray, np.ndarray] | None:
        """CNN-t's reading of the newest step; its stream of frames is refilled from the
        recent scans where it skipped steps the registration fixed alone."""
        if self.translation is None:
            return None
        i = len(self.stamps_ns)
        if self._pushed == i - 1:
            images = self._recent.images(1)
        else:
            reset = getattr(self.translation, "reset", None)
            if reset is not None:
                reset()
            images = self._recent.images(self.translation.n_previous + 1)
        with self.timer("cnn"):
            for image in images[:-1]:
                self.translation.push(image)
            out = self.translation.push(images[-1])
        self._pushed = i
        return out

    def _refined(self, R: np.ndarray, t: np.ndarray) -> np.ndarray:
        """The newest step's translation refined on the older frames warped by the estimates
        (the refining CNN-t); the first N - 1 steps keep the first pass's."""
        from cnnslam.nn.models import refine_translations

        n = self.refiner.n_previous
        frames = self._recent.images(n + 1)
        if len(self._motions) < n - 1 or len(frames) < n + 1:
            return t
        older = list(self._motions)[len(self._motions) - (n - 1) :]
        steps = np.stack([np.eye(4), *older, make_pose(R, t)])
        return refine_translations(self.refiner, np.stack(frames), steps)[-1][:3, 3].copy()

    def _add_imu_factors(self, i: int, stamp_ns: int, velocity_m_s: np.ndarray) -> None:
        """Roll/pitch from the accelerometer (the world is the first scan's frame, whose measured
        gravity is the reference; the step's velocity removes the centripetal term of turns),
        and in full-IMU mode a preintegrated ImuFactor (there the graph's first pose may tilt:
        the first sweep misreads gravity by the start's acceleration)."""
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
    """The rotation of each step: the IMU where it covers the step, otherwise (when the caller
    hands the recent frames) CNN-R or the classifiers of Sec. III-C, otherwise the last step's
    (constant velocity)."""

    def __init__(self, imu=None, networks=None, warn: Callable[[str], None] = log.warning):
        self.imu = imu  # imu.ImuRotations or None
        self.networks = networks  # NetworkRotations or None
        self.warn = warn
        self.counts: dict[str, int] = {}
        self._last = (np.eye(3), np.eye(3) * 0.05**2)

    def between(
        self, t0_ns: int, t1_ns: int, recent: RecentFrames | None = None
    ) -> tuple[np.ndarray, np.ndarray, str]:
        if self.imu is not None:
            result = self.imu.between(t0_ns, t1_ns)
            if result is not None:
                return (*result, "imu")
        images = recent.images(8) if recent is not None and self.networks is not None else []
        if images:
            if self.imu is not None:
                self.warn("IMU gap: rotation of the step from the rotation network")
            return self.networks.rotation(images, recent.scans(2))
        return (*self._last, "constant-velocity")

    def count(self, source: str, R: np.ndarray) -> None:
        """The step's rotation R is done, from source: counted, and the next constant velocity."""
        self.counts[source] = self.counts.get(source, 0) + 1
        self._last = (R, self._last[1])

    def moving_start(self, first_step: np.ndarray, stamp_ns: int) -> bool:
        """The first step moved (registration says so): the quiet IMU of the first second was a
        steady drive, not a stop, and the rate it read is no gyro bias; forget it (True)."""
        if self.imu is None or self.imu.bias is None:
            return False
        if np.linalg.norm(first_step[:3, 3]) < MOVING_START_M:
            return False
        self.warn("the log starts moving: no gyro bias from its first second")
        self.imu.bias = None
        return True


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


def translation_model(cfg, n_rings: int | None = None):
    """The CNN-t of a ModelConfig, or the shipped one for a sensor of n_rings beams."""
    from cnnslam.nn.models import TranslationModel

    default = shipped.translation_for(n_rings)
    path = _checkpoint(cfg.checkpoint, default, "translation", "model.checkpoint")
    return TranslationModel.load(path, threads=cfg.threads, mirror=cfg.mirror_average)


def translation_refiner(cfg, first):
    """The refining CNN-t of a ModelConfig (None when model.refine is off); it must encode the
    scans as the first pass does, since it reads the same matrices warped."""
    from cnnslam.nn.models import TranslationModel

    if not cfg.refine:
        return None
    off = ", or model.refine: false"
    adapted = first.adapted
    if cfg.refine_checkpoint is None and adapted is not None and first.path is not None:
        # An adapted CNN-t brings the refiner trained on its own errors, or none.
        if not adapted.get("refiner"):
            return None
        path = first.path.with_name(adapted["refiner"])
        if not path.is_file():
            raise CheckpointError(
                f"{path}: the refiner of the adapted {first.path.name} is missing (keep the "
                f"two files together{off})"
            )
    else:
        if cfg.refine_checkpoint is None and first.encoder().n_rings != 64:
            return None  # the shipped refiner reads the 64-beam CNN-t's matrices only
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


def registration(cfg, process: bool = False):
    """The Registration of a RegistrationConfig; process: run in a worker process beside the
    reader and map threads (RegistrationProcess)."""
    from cnnslam.registration import Registration, RegistrationProcess

    return (RegistrationProcess if process else Registration)(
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
        min_point_share=cfg.min_point_share,
        num_threads=cfg.threads,
    )
