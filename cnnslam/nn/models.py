# SPDX-License-Identifier: MIT
"""Numpy-in, numpy-out wrappers of the trained networks, as the pipeline uses them.

Frames are encoded matrices [3, rings, cols] (cnnslam.lidar.encoding). `predict` takes N+1 of
them in time order, oldest first and the current frame last; `push` takes one frame at a time,
keeps the first-layer features of the last N frames and returns None for the first frame only:
until N previous frames exist the oldest one is repeated in the missing pairs (an approximation
for the first N-1 steps of a sequence).
Estimates are the motion of frame n in frame n-1; covariances are in m^2 or rad^2 (rotation
covariances live in the tangent space of R: R_true = R Exp(delta), delta ~ N(0, cov)).
With `mirror=True` every estimate is the mean of the network on the frames and on their mirror
image (encoding.mirror_columns, the motion mapped back with MIRROR_SIGN): twice the work, less
of the network's scene-dependent error.
"""

from __future__ import annotations

import collections
from pathlib import Path

import numpy as np
import torch

from cnnslam.errors import CheckpointError
from cnnslam.geometry import matrix_to_rpy, rpy_to_matrix, so3_exp
from cnnslam.lidar.encoding import (
    MIRROR_SIGN,
    Encoder,
    EncoderSettings,
    rotated_encodings,
    warp_older,
)
from cnnslam.nn.checkpoint import load_network
from cnnslam.nn.classification import Comparator, window_estimate
from cnnslam.nn.regression import OUTPUTS, OdometryNet


class _RegressionModel:
    """Shared streaming machinery of the translation and rotation models."""

    _part = "t"  # which block of the outputs this model exposes: "t" or "R"

    def __init__(
        self, net: OdometryNet, encoder: dict, threads: int | None = None, mirror: bool = False
    ) -> None:
        kind = net.config.kind if isinstance(net, OdometryNet) else "classifier"
        if self._part not in kind or kind == "classifier":
            raise CheckpointError(
                f"a {type(self).__name__} needs a CNN-{self._part} or CNN-Rt network, "
                f"the checkpoint holds CNN-{kind}"
            )
        if threads:
            torch.set_num_threads(threads)
        self.net = net.eval()
        self.settings = EncoderSettings(**encoder)
        first = 3 if (kind == "Rt" and self._part == "R") else 0
        self._sel = slice(first, first + 3)
        self._scale = net.output_scale()[self._sel].double().numpy()
        self.mirror = mirror
        self._mirror_sign = torch.tensor(MIRROR_SIGN[OUTPUTS[kind]], dtype=torch.float32)
        self._cache: collections.deque = collections.deque(maxlen=net.config.n_previous + 1)
        self.warp_by_elevation = False  # a refiner's warp (Encoder.warp), from its training
        self.path: Path | None = None  # the checkpoint file, when loaded from one
        self.adapted: dict | None = None  # `cnnslam adapt`'s record of a checkpoint it wrote

    @classmethod
    def load(cls, path: str | Path, threads: int | None = None, mirror: bool = False):
        """The model of a checkpoint file."""
        net, ckpt = load_network(path)
        model = cls(net, ckpt.encoder, threads, mirror)
        data = (ckpt.meta.get("train_config") or {}).get("data") or {}
        model.warp_by_elevation = data.get("refine_warp", "ring") == "elevation"
        model.path = Path(path)
        adapted = ckpt.meta.get("adapted")
        model.adapted = adapted if isinstance(adapted, dict) else None
        return model

    @property
    def n_previous(self) -> int:
        return self.net.config.n_previous

    def encoder(self) -> Encoder:
        """An encoder with the settings the network was trained on."""
        return Encoder.from_settings(self.settings)

    def reset(self) -> None:
        """Forget the cached frames (start of a new sequence)."""
        self._cache.clear()

    def _check(self, images: np.ndarray) -> torch.Tensor:
        c = self.net.config
        want = (3, c.n_rings, c.cols)
        if tuple(images.shape[-3:]) != want:
            raise ValueError(f"frames must be {want}, got {tuple(images.shape[-3:])}")
        a = np.ascontiguousarray(images, dtype=np.float32)
        # Read-only input (a memory-mapped cache): torch wants to own writable memory.
        return torch.from_numpy(a if a.flags.writeable else a.copy())

    def _views(self, x: torch.Tensor) -> torch.Tensor:
        """A batch of one [1, ...] -> [1, ...], or [2, ...] with its mirror image."""
        return torch.cat([x, x.flip(-1)]) if self.mirror else x

    def _output(self, mean: torch.Tensor, log_var: torch.Tensor) -> tuple[np.ndarray, np.ndarray]:
        if self.mirror:
            # Mean of the two views; the mean of their variances (their errors correlate).
            var = log_var.exp().mean(0, keepdim=True)
            mean = (mean[:1] + mean[1:] * self._mirror_sign) / 2
            log_var = var.log()
        mu = mean[0, self._sel].double().numpy() / self._scale
        var = np.exp(log_var[0, self._sel].double().numpy()) / self._scale**2
        return mu, var

    def _raw_predict(self, images: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        n1 = self.n_previous + 1
        if images.ndim != 4 or images.shape[0] != n1:
            raise ValueError(f"expected {n1} frames [N+1, 3, rings, cols], got {images.shape}")
        with torch.inference_mode():
            return self._output(*self.net(self._views(self._check(images)[None])))

    def _raw_pair(self, previous: np.ndarray, current: np.ndarray):
        # The previous frame repeated in every pair slot: exact for N = 1, the warm-up
        # approximation of push() otherwise.
        return self._raw_predict(np.stack([previous] * self.n_previous + [current]))

    def _raw_push(self, image: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        with torch.inference_mode():
            # Sec. III-B speed trick: the first layer of each frame is computed once.
            x = self._views(self._check(image)[None])
            self._cache.append(self.net.cnn.frame_features(x))
            if len(self._cache) < 2:
                return None
            # Warm-up (fewer than N previous frames): the oldest frame stands in for the missing.
            frames = [self._cache[0]] * (self._cache.maxlen - len(self._cache)) + list(self._cache)
            feats = torch.stack(frames, dim=1)
            return self._output(*self.net.forward_frame_features(feats))


class TranslationModel(_RegressionModel):
    """CNN-t: translation (m) of frame n in frame n-1 and its 3x3 covariance (m^2)."""

    _part = "t"

    def predict(self, images: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Frames [N+1, 3, rings, cols], current last -> (t_xyz (3,), cov (3, 3))."""
        mu, var = self._raw_predict(images)
        return mu, np.diag(var)

    def predict_pair(self, previous: np.ndarray, current: np.ndarray):
        """Two frames [3, rings, cols] -> (t, cov), without the stream of older frames."""
        mu, var = self._raw_pair(previous, current)
        return mu, np.diag(var)

    def push(self, image: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """Next frame [3, rings, cols] -> (t, cov); None for the first frame of a sequence."""
        out = self._raw_push(image)
        return None if out is None else (out[0], np.diag(out[1]))


def refine_translations(
    refiner: TranslationModel, images, motions: np.ndarray, iterations: int = 1
) -> np.ndarray:
    """Step motions (F, 4, 4) of frames 0..F-1 (motion f: frame f in f-1; rotations known)
    with each translation refined, in time order, by a network trained on warped samples
    (training.datasets.Refine): the older frames warped into frame f by the estimates so far,
    the network reads the motion left, u, and t becomes t + R u. Frames with fewer than N
    previous frames keep their estimate."""
    est = np.array(motions, dtype=np.float64)
    enc = refiner.encoder()
    n = refiner.n_previous
    for f in range(n, len(est)):
        frames = np.asarray(images[f - n : f + 1], dtype=np.float32)
        for _ in range(iterations):
            older = warp_older(enc, frames, est[f - n + 1 : f + 1], refiner.warp_by_elevation)
            u, _ = refiner.predict(older)
            est[f, :3, 3] += est[f, :3, :3] @ u
    return est


class RotationModel(_RegressionModel):
    """CNN-R: rotation of frame n in frame n-1 (3x3 matrix) and its tangent covariance (rad^2)."""

    _part = "R"

    def predict(self, images: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Frames [N+1, 3, rings, cols], current last -> (R (3, 3), cov (3, 3))."""
        w, var = self._raw_predict(images)
        return so3_exp(w), np.diag(var)

    def predict_pair(self, previous: np.ndarray, current: np.ndarray):
        """Two frames [3, rings, cols] -> (R, cov), e.g. to bridge an IMU gap."""
        w, var = self._raw_pair(previous, current)
        return so3_exp(w), np.diag(var)

    def push(self, image: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """Next frame -> (R, cov); None for the first frame of a sequence."""
        out = self._raw_push(image)
        return None if out is None else (so3_exp(out[0]), np.diag(out[1]))


class ClassifierRotationModel:
    """Rotation from the per-axis classifiers of Sec. III-C, on fine (e.g. 0.2 deg) matrices."""

    def __init__(
        self,
        nets: dict[str, Comparator],
        encoder: dict,
        window: int = 3,
        missing_sigma_rad: float = 0.1,
        threads: int | None = None,
    ) -> None:
        if threads:
            torch.set_num_threads(threads)
        self.nets = {a: n.eval() for a, n in nets.items()}
        self.settings = EncoderSettings(**encoder)
        self._encoder = Encoder.from_settings(self.settings)
        self.window = window
        self.missing_sigma_rad = missing_sigma_rad  # sigma of an axis without a classifier
        self._prev: np.ndarray | None = None

    @classmethod
    def load(cls, paths: list[str | Path], window: int = 3, threads: int | None = None):
        """One checkpoint per axis (x, y and/or z); their encoder settings must agree."""
        nets, enc = {}, None
        for p in paths:
            net, ckpt = load_network(p)
            if not isinstance(net, Comparator):
                raise CheckpointError(f"{p}: not a rotation classifier checkpoint")
            if enc is not None and ckpt.encoder != enc:
                raise CheckpointError(f"{p}: encoder settings differ from the other classifiers")
            nets[net.config.axis], enc = net, ckpt.encoder
        if enc is None:
            raise CheckpointError("no classifier checkpoint given")
        return cls(nets, enc, window=window, threads=threads)

    def encoder(self) -> Encoder:
        return self._encoder

    def probabilities(self, axis: str, prev_image: np.ndarray, cands: np.ndarray) -> np.ndarray:
        """Softmax over the candidate scores of one axis."""
        with torch.inference_mode():
            prev = torch.from_numpy(np.ascontiguousarray(prev_image, dtype=np.float32))
            c = torch.from_numpy(np.ascontiguousarray(cands, dtype=np.float32))
            return torch.softmax(self.nets[axis](prev[None], c[None])[0], 0).double().numpy()

    def axis_probabilities(
        self, prev_image: np.ndarray, xyz: np.ndarray, intensity: np.ndarray, ring: np.ndarray
    ) -> dict[str, np.ndarray]:
        """Class probabilities of every axis with a classifier: M_{n-1} against scan n's points."""
        out = {}
        for axis, net in self.nets.items():
            cands = rotated_encodings(
                self._encoder, xyz, intensity, ring, axis, net.config.angles_rad()
            )
            out[axis] = self.probabilities(axis, prev_image, cands)
        return out

    def estimate_with(
        self,
        probs: dict[str, np.ndarray],
        R_other: np.ndarray,
        cov_other: np.ndarray,
        window: int | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """(R, cov): the axes with a classifier from it, roll, pitch or yaw of the others from
        another estimate (R_other, cov_other; e.g. CNN-R)."""
        rpy = dict(zip("xyz", matrix_to_rpy(R_other), strict=True))
        var = dict(zip("xyz", np.diag(cov_other), strict=True))
        for axis, p in probs.items():
            a = self.nets[axis].config.angles_rad()
            rpy[axis], sigma = window_estimate(p, a, window or self.window)
            var[axis] = sigma**2
        return rpy_to_matrix(rpy["x"], rpy["y"], rpy["z"]), np.diag([var[a] for a in "xyz"])

    def estimate(
        self, probs: dict[str, np.ndarray], window: int | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """(R (3, 3), cov (3, 3)) from per-axis probabilities with window W (Eqs. 14-15); an
        axis without a classifier turns by 0 with sigma missing_sigma_rad."""
        return self.estimate_with(probs, np.eye(3), np.eye(3) * self.missing_sigma_rad**2, window)

    def predict(
        self, prev_image: np.ndarray, xyz: np.ndarray, intensity: np.ndarray, ring: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """M_{n-1} [3, rings, cols] and the points of scan n -> (R (3, 3), cov (3, 3))."""
        return self.estimate(self.axis_probabilities(prev_image, xyz, intensity, ring))

    def push(self, xyz: np.ndarray, intensity: np.ndarray, ring: np.ndarray):
        """Next scan's points -> (R, cov) against the previous scan, None for the first one."""
        out = None
        if self._prev is not None:
            out = self.predict(self._prev, xyz, intensity, ring)
        self._prev = self._encoder.encode(xyz, intensity, ring)
        return out

    def reset(self) -> None:
        self._prev = None
