# SPDX-License-Identifier: MIT
"""Training data: logs encoded once into cached .npy matrices, with the ground-truth motions.

The target of frame n is its motion in frame n-1, inv(T_{n-1}) T_n (paper Sec. III-B), from the
log's ground truth interpolated at the scan stamps. A synthetic in-memory sequence stands in for
logs in tests.
"""

from __future__ import annotations

import hashlib
import json
import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from torch.utils.data import Dataset

from cnnslam.errors import ConfigError, InputError
from cnnslam.geometry import (
    interpolate_poses,
    make_pose,
    rot_x,
    rot_y,
    rot_z,
    so3_log,
    step_motions,
)
from cnnslam.lidar.encoded_set import (  # save_encoded: simulation.log still imports it here
    ENCODED_SUFFIX,
    read_encoded,
    save_encoded,
    save_npy,
)
from cnnslam.lidar.encoding import (
    MIRROR_SIGN,
    Encoder,
    mirror_columns,
    rotated_encodings,
    scaled_world,
    warp_older,
)
from cnnslam.nn.regression import OUTPUTS

log = logging.getLogger(__name__)

RING_COUNTS = (16, 32, 64, 128)


@dataclass
class Sequence:
    """Encoded frames of one log and the motion of each frame in the previous one."""

    name: str
    images: np.ndarray  # (F, 3, rings, cols) float32, possibly memory-mapped
    motion: np.ndarray  # (F, 4, 4) float64; motion[0] is the identity

    def __len__(self) -> int:
        return int(self.images.shape[0])


def _open(path: Path):
    from cnnslam.io.registry import open_log  # io stays out of the numeric core

    return open_log(path)


def log_ring_count(path: str | Path) -> int:
    """Rows needed for a log: its first scan's highest ring + 1, rounded up to 16/32/64/128."""
    reader = _open(Path(path))
    for scan in reader:
        if scan.ring is None or len(scan) == 0:
            raise InputError(f"{path}: scans carry no ring indices")
        top = int(scan.ring.max()) + 1
        return next((r for r in RING_COUNTS if r >= top), top)
    raise InputError(f"{path}: log holds no scans")


def _cache_stem(path: Path, cache_dir: str | Path, what) -> Path:
    """Where a log's cache files start: its name and a hash of the log file and of `what` (the
    encoder settings, or "clouds"), so that a changed log or encoder misses the cache."""
    st = path.stat()
    key = json.dumps([str(path.resolve()), st.st_size, st.st_mtime_ns, what])
    return Path(cache_dir) / f"{path.stem}-{hashlib.sha1(key.encode()).hexdigest()[:12]}"


def cache_paths(path: str | Path, encoder: Encoder, cache_dir: str | Path) -> tuple[Path, Path]:
    """Where the encoded frames and motions of a log are cached."""
    path = Path(path)
    stem = _cache_stem(path, cache_dir, encoder.settings.to_dict())
    return stem.with_suffix(".images.npy"), stem.with_suffix(".motion.npy")


def encode_log(path: str | Path, encoder: Encoder, cache_dir: str | Path) -> Sequence:
    """The log's sequence, encoded once and cached as .npy (memory-mapped on later reads)."""
    path = Path(path)
    img_path, mot_path = cache_paths(path, encoder, cache_dir)
    if img_path.is_file() and mot_path.is_file():
        return Sequence(path.stem, np.load(img_path, mmap_mode="r"), np.load(mot_path))
    images = []
    motion = _read_log(path, lambda scan: images.append(encoder.encode_scan(scan)))
    Path(cache_dir).mkdir(parents=True, exist_ok=True)
    save_npy(img_path, np.stack(images))
    save_npy(mot_path, motion)
    log.info("encoded %s: %d frames -> %s", path.name, len(images), img_path)
    return Sequence(path.stem, np.load(img_path, mmap_mode="r"), motion)


def _read_log(path: Path, each_scan) -> np.ndarray:
    """Call each_scan on every scan of a log; the motion (F, 4, 4) of each scan in the one before,
    from the log's ground truth at the scan stamps."""
    reader = _open(path)
    stamps = []
    for scan in reader:
        each_scan(scan)
        stamps.append(scan.stamp_ns)
    gt = reader.ground_truth() if hasattr(reader, "ground_truth") else None
    if hasattr(reader, "close"):
        reader.close()
    if gt is None or len(gt) == 0:
        raise InputError(f"{path}: log has no ground truth to train on")
    if len(stamps) < 2:
        raise InputError(f"{path}: need at least 2 scans, found {len(stamps)}")
    return step_motions(interpolate_poses(gt.stamp_ns, gt.T, np.asarray(stamps, dtype=np.int64)))


@dataclass
class Clouds:
    """The points of every scan of one log, end to end, and the motion of each scan in the one
    before: the roll and pitch classifiers re-encode every candidate from the points."""

    name: str
    xyz: np.ndarray  # (P, 3) float32, possibly memory-mapped
    intensity: np.ndarray  # (P,) float32
    ring: np.ndarray  # (P,) int16
    offsets: np.ndarray  # (F + 1,) int64: scan f holds the points offsets[f]:offsets[f + 1]
    motion: np.ndarray  # (F, 4, 4) float64; motion[0] is the identity

    def __len__(self) -> int:
        return len(self.offsets) - 1

    def scan(self, f: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        s = slice(int(self.offsets[f]), int(self.offsets[f + 1]))
        return np.asarray(self.xyz[s]), np.asarray(self.intensity[s]), np.asarray(self.ring[s])


CLOUD_PARTS = ("xyz", "intensity", "ring", "offsets", "motion")


def load_clouds(path: str | Path, cache_dir: str | Path) -> Clouds:
    """A log's points and motions, read once and cached as .npy (memory-mapped on later reads)."""
    path = Path(path)
    stem = _cache_stem(path, cache_dir, "clouds")
    files = {k: stem.with_suffix(f".clouds-{k}.npy") for k in CLOUD_PARTS}
    if not all(f.is_file() for f in files.values()):
        xyz, inten, ring = [], [], []

        def keep(scan) -> None:
            if scan.ring is None:
                raise InputError(f"{path}: scans carry no ring indices")
            n = len(scan)
            xyz.append(np.asarray(scan.xyz, dtype=np.float32))
            i = scan.intensity
            inten.append(np.zeros(n, np.float32) if i is None else np.asarray(i, np.float32))
            ring.append(np.asarray(scan.ring, dtype=np.int16))

        motion = _read_log(path, keep)
        parts = {
            "xyz": np.concatenate(xyz),
            "intensity": np.concatenate(inten),
            "ring": np.concatenate(ring),
            "offsets": np.r_[0, np.cumsum([len(r) for r in ring])].astype(np.int64),
            "motion": motion,  # last: its presence marks the cache whole
        }
        Path(cache_dir).mkdir(parents=True, exist_ok=True)
        for k in CLOUD_PARTS:
            save_npy(files[k], parts[k])
        log.info("cached the points of %s: %d scans -> %s", path.name, len(motion), stem)
    a = {k: np.load(f, mmap_mode="r") for k, f in files.items()}
    offsets, motion = np.array(a["offsets"]), np.array(a["motion"])
    return Clouds(path.stem, a["xyz"], a["intensity"], a["ring"], offsets, motion)


def load_encoded(images_path: str | Path, encoder: Encoder) -> Sequence:
    """A drive written by `cnnslam dataset --encoded` (cnnslam.lidar.encoded_set), memory-mapped.

    Its encoder settings must be the training encoder's: a network trained on one layout reads
    nothing sensible from another.
    """
    p = Path(images_path)
    images, motion, found = read_encoded(p)
    if found != encoder.settings.to_dict():
        raise InputError(f"{p}: encoded with {found}, the training encoder is {encoder.settings}")
    if images.shape[1:] != encoder.shape:
        raise InputError(f"{p}: frames {images.shape[1:]}, the encoder's {encoder.shape}")
    return Sequence(p.name[: -len(ENCODED_SUFFIX)], images, motion)


def synthetic_sequence(
    n_frames: int, encoder: Encoder, seed: int = 0, name: str = "synthetic"
) -> Sequence:
    """A vehicle driving through random walls and poles, seen by an idealised LiDAR."""
    rng = np.random.default_rng(seed)
    world = _synthetic_world(rng, length_m=n_frames * 2.0 + 60.0)
    # Forward speed 0.3-1.5 m per frame, a slow random yaw rate, a little lateral and vertical.
    speed = rng.uniform(0.3, 1.5) + 0.3 * np.sin(np.arange(n_frames) / rng.uniform(5, 15))
    yaw_rate = np.radians(rng.uniform(-1.5, 1.5)) * np.cos(np.arange(n_frames) / 7.0)
    motion = np.empty((n_frames, 4, 4))
    for n in range(n_frames):
        t = [speed[n], rng.normal(0, 0.03), rng.normal(0, 0.01)]
        motion[n] = make_pose(rot_z(yaw_rate[n]), t) if n else np.eye(4)
    T = np.empty_like(motion)
    T[0] = make_pose(t=[0.0, 0.0, 1.8])
    for n in range(1, n_frames):
        T[n] = T[n - 1] @ motion[n]
    images = np.stack([_sense(world, T[n], encoder, rng) for n in range(n_frames)])
    return Sequence(name, images, motion)


def _synthetic_world(rng: np.random.Generator, length_m: float) -> np.ndarray:
    """Points (M, 4) x, y, z, intensity on a ground plane, building walls and poles."""
    parts = []
    g = rng.uniform([-40, -40], [length_m, 40], (40_000, 2))
    parts.append(np.c_[g, rng.normal(0, 0.02, len(g)), 0.2 + 0.1 * rng.random(len(g))])
    for side in (-1, 1):
        x0 = -40.0
        while x0 < length_m:  # walls at varying distance, with gaps
            w = rng.uniform(5, 25)
            y = side * rng.uniform(6, 20)
            k = int(w * 60)
            parts.append(
                np.c_[
                    rng.uniform(x0, x0 + w, k),
                    y + rng.normal(0, 0.05, k),
                    rng.uniform(0, rng.uniform(3, 12), k),
                    np.full(k, rng.uniform(0.1, 0.9)),
                ]
            )
            x0 += w + rng.uniform(0, 8)
    for _ in range(int(length_m / 3)):  # poles and trunks
        c = rng.uniform([-40, -25], [length_m, 25])
        k = 150
        a = rng.uniform(0, 2 * np.pi, k)
        r = rng.uniform(0.1, 0.5)
        parts.append(
            np.c_[c[0] + r * np.cos(a), c[1] + r * np.sin(a), rng.uniform(0, 5, k), rng.random(k)]
        )
    return np.concatenate(parts)


def _sense(world: np.ndarray, T: np.ndarray, encoder: Encoder, rng) -> np.ndarray:
    """Encoded view from pose T: rings by elevation between -25 and +3 deg, 0.5-80 m range."""
    p = (world[:, :3] - T[:3, 3]) @ T[:3, :3]
    d = np.hypot(p[:, 0], p[:, 1])
    elev = np.degrees(np.arctan2(p[:, 2], d))
    ring = np.floor((elev + 25.0) / 28.0 * encoder.n_rings).astype(np.int64)
    ok = (d > 0.5) & (d < 80) & (ring >= 0) & (ring < encoder.n_rings)
    return encoder.encode(p[ok] + rng.normal(0, 0.01, (ok.sum(), 3)), world[ok, 3], ring[ok])


def motion_targets(motion: np.ndarray) -> np.ndarray:
    """(F, 4, 4) motions -> (F, 6): translation (m) then rotation vector (rad)."""
    return np.stack([np.r_[m[:3, 3], so3_log(m[:3, :3])] for m in motion])


class PairDataset(Dataset):
    """Samples (frames n-N..n [N+1, 3, rings, cols], target) for the regression networks.

    Augmentations (training only) make the same place appear with different motions, so the
    network must read the motion from the two frames instead of recognising the place and
    recalling its speed: small yaw turns of the sensor, the mirror image (the world reflected in
    the sensor's x-z plane), the whole world scaled about the sensor by a factor in [1/w, w]
    (log-uniform; the translation scales with it, so the same scene shows another speed) and
    the intensity channel scaled by a random gain in [1/g, g] (log-uniform) or dropped, so that
    the geometry must carry the motion too.
    """

    def __init__(
        self,
        sequences: list[Sequence],
        n_previous: int,
        kind: str,
        scale: np.ndarray,
        augment_yaw_deg: float = 0.0,
        seed: int = 0,
        mirror_prob: float = 0.0,
        intensity_gain: float = 1.0,
        intensity_drop_prob: float = 0.0,
        world_scale: float = 1.0,
        refine: Refine | None = None,
        first_pass: list[np.ndarray] | None = None,
    ) -> None:
        if intensity_gain < 1.0 or not 0.0 <= intensity_drop_prob <= 1.0:
            raise ConfigError("intensity gain must be >= 1 and its drop probability in [0, 1]")
        if world_scale < 1.0:
            raise ConfigError(f"world scale must be >= 1 (a range [1/w, w]), found {world_scale}")
        self.seqs = sequences
        self.n = n_previous
        self.cols = OUTPUTS[kind]
        self.scale = np.asarray(scale, dtype=np.float32)
        self.targets = [motion_targets(s.motion) for s in sequences]
        self.index = [(i, f) for i, s in enumerate(sequences) for f in range(n_previous, len(s))]
        self.augment_yaw_deg = augment_yaw_deg
        self.mirror_prob = mirror_prob
        self.log_gain = np.log(intensity_gain)
        self.intensity_drop_prob = intensity_drop_prob
        self.log_world = np.log(world_scale)
        self.rng = np.random.default_rng(seed)
        self.seed = seed
        self.refine = refine
        if refine is not None and kind != "t":
            raise ConfigError(f"a refining network regresses the translation only, not {kind}")
        if first_pass is not None and (
            refine is None or [len(e) for e in first_pass] != [len(q) for q in sequences]
        ):
            raise ConfigError("first-pass errors need a refining dataset and one row per frame")
        self.first_pass = first_pass

    def __len__(self) -> int:
        return len(self.index)

    def __getitem__(self, k: int) -> tuple[torch.Tensor, torch.Tensor]:
        i, f = self.index[k]
        d = self._draw(i, f)
        if self.refine is not None:
            # Validation draws the same warps every epoch.
            rng = np.random.default_rng((self.seed, k)) if self.refine.fixed else self.rng
            d["warp"] = self.refine.draw(rng, self.targets[i][f - self.n + 1 : f + 1, :3])
            if self.first_pass is not None:
                d["warp"] += self.first_pass[i][f - self.n + 1 : f + 1]
        return self._sample(i, f, d)

    def _draw(self, i: int, f: int) -> dict:
        """One draw of the augmentations for a sample ending at frame f of sequence i."""
        d = {
            "shift": 0,
            "mirror": False,
            "gain": None,
            "world": 1.0,
            "warp": None,  # a refining network's: drawn in __getitem__
        }
        if self.augment_yaw_deg > 0:
            # Small turns only: the vehicle's own shadow and the road ahead fix the heading.
            max_cols = int(self.augment_yaw_deg / 360.0 * self.seqs[i].images.shape[-1])
            d["shift"] = int(self.rng.integers(-max_cols, max_cols + 1))
        if self.mirror_prob > 0 and self.rng.random() < self.mirror_prob:
            d["mirror"] = True
        if self.log_gain > 0 or self.intensity_drop_prob > 0:
            # Another sensor's reflectance scale, or none: the geometry must carry the motion,
            # since no simulator's reflectance is a real sensor's.
            drop = self.rng.random() < self.intensity_drop_prob
            d["gain"] = 0.0 if drop else np.exp(self.rng.uniform(-self.log_gain, self.log_gain))
        if self.log_world > 0:
            # The same scene at another speed: a network that recalls a scene's speed errs here.
            d["world"] = float(np.exp(self.rng.uniform(-self.log_world, self.log_world)))
        return d

    def _sample(self, i: int, f: int, d: dict) -> tuple[torch.Tensor, torch.Tensor]:
        frames = np.array(self.seqs[i].images[f - self.n : f + 1], dtype=np.float32)
        if d["warp"] is not None:
            motion = self.seqs[i].motion[f - self.n + 1 : f + 1]
            frames, target = self.refine.warp(frames, motion, d["warp"])
        else:
            target = self.targets[i][f].copy()
        if d["shift"]:
            # The whole sample seen by a sensor turned by s cones: a column shift of every frame
            # (encoding.py), and the motion's vectors turn with it (T' = Rz T Rz^T).
            s = d["shift"]
            frames = np.roll(frames, s, axis=-1)
            Rz = rot_z(2 * np.pi * s / frames.shape[-1])
            target = np.r_[Rz @ target[:3], Rz @ target[3:]]
        if d["mirror"]:
            frames, target = mirror_columns(frames), target * MIRROR_SIGN
        if d["gain"] is not None:
            frames[:, 2] *= np.float32(d["gain"])
        if d["world"] != 1.0:
            frames = scaled_world(frames, d["world"])
            target = np.r_[target[:3] * d["world"], target[3:]]
        y = (target[self.cols] * self.scale).astype(np.float32)
        return torch.from_numpy(frames), torch.from_numpy(y)


@dataclass
class Refine:
    """Samples for the refining CNN-t: the older frames warped (Encoder.warp) into the current
    frame by the true motions plus an error, true rotation and translation t + e, with
    e = s t + g, s ~ N(0, rel) once per sample (a scene read long or short) and g ~ N(0, sigma_m)
    per step and axis. The target is the motion left: the translation of the current frame in
    the warped previous one, u = R^T (t - t'); the estimate refined is t' + R u."""

    encoder: Encoder
    sigma_m: np.ndarray  # (3,) per axis
    rel: float = 0.0
    fixed: bool = False  # the same draw for a sample every time (validation)
    by_elevation: bool = False  # Encoder.warp: each point to the ring of its new elevation

    def draw(self, rng: np.random.Generator, t: np.ndarray) -> np.ndarray:
        """Errors (N, 3) of the N step translations t (N, 3), oldest first."""
        s = rng.normal(0.0, self.rel) if self.rel > 0 else 0.0
        return s * t + rng.normal(0.0, 1.0, t.shape) * self.sigma_m

    def warp(self, frames: np.ndarray, motion: np.ndarray, err: np.ndarray):
        """frames [N+1, 3, rings, cols] (current last), their N step motions (N, 4, 4) and the
        errors of their translations -> the warped frames and the 6-vector target."""
        est = np.array(motion, dtype=np.float64)
        est[:, :3, 3] += err
        out = warp_older(self.encoder, frames, est, self.by_elevation)
        R = motion[-1][:3, :3]
        u = R.T @ (motion[-1][:3, 3] - est[-1][:3, 3])
        return out, np.r_[u, 0.0, 0.0, 0.0]


def first_pass_errors(model, seq: Sequence) -> np.ndarray:
    """(F, 3): the error of a first-pass CNN-t's translations along a drive, estimate less
    truth, streamed as the pipeline streams them (push, its warm-up included); row 0 is zero.
    In a world that model never saw, these are the errors a refiner meets on a test log: whole
    stretches read long or short, which Refine's Gaussian draws do not hold."""
    model.reset()
    out = np.zeros((len(seq), 3))
    for f in range(len(seq)):
        pred = model.push(np.asarray(seq.images[f], dtype=np.float32))
        if pred is not None:
            out[f] = pred[0] - seq.motion[f][:3, 3]
    return out


class YawClassDataset(Dataset):
    """Samples (M_{n-1}, candidates [K, 3, rings, cols], class) for the yaw classifier (III-C).

    Candidates are column shifts of the fine matrix M_n, so the class centres must be whole
    cones (e.g. 57 classes over +-5.7 deg at 0.2 deg); roll and pitch candidates need the points
    (TiltClassDataset).

    Training options: `uniform_classes` turns M_n by a whole number of cones so that the target
    class is drawn uniformly (a column shift is an exact turn about the vertical axis, the yaw
    changes by the same angle; the real yaws of a drive are mostly near 0); `candidates` scores
    only K of the classes per sample: the true one, its two neighbours on each side (they shape
    the window estimate of Eqs. 14-15) and random others. Gamma scores every candidate alone, so
    the softmax over a subset trains the same scores at K / n_classes of the cost.
    """

    def __init__(
        self,
        sequences: list[Sequence],
        angles_rad: np.ndarray,
        uniform_classes: bool = False,
        candidates: int | None = None,
        seed: int = 0,
    ) -> None:
        self.seqs = sequences
        cols = sequences[0].images.shape[-1] if sequences else 1800
        step = 2 * np.pi / cols
        shifts = angles_rad / step
        if not np.allclose(shifts, np.round(shifts), atol=1e-6):
            raise ConfigError("yaw classes must sit on whole cones of the encoding (odd count)")
        if candidates is not None and not 2 <= candidates <= len(angles_rad):
            raise ConfigError(f"classifier candidates must be in 2..{len(angles_rad)}")
        self.step = step
        self.shifts = np.round(shifts).astype(int)
        self.angles = angles_rad
        self.uniform = uniform_classes
        self.candidates = candidates
        self.rng = np.random.default_rng(seed)
        self.yaw = [np.array([so3_log(m[:3, :3])[2] for m in s.motion]) for s in sequences]
        self.index = [(i, f) for i, s in enumerate(sequences) for f in range(1, len(s))]

    def __len__(self) -> int:
        return len(self.index)

    def __getitem__(self, k: int) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        i, f = self.index[k]
        prev = np.array(self.seqs[i].images[f - 1], dtype=np.float32)
        cur = np.array(self.seqs[i].images[f], dtype=np.float32)
        yaw = self.yaw[i][f]
        c = int(np.argmin(np.abs(self.angles - yaw)))
        if self.uniform:
            # M_n turned by -d cones: the same returns seen from a sensor turned by +d cones.
            d = int(self.shifts[int(self.rng.integers(len(self.shifts)))] - self.shifts[c])
            cur = np.roll(cur, -d, axis=-1)
            c = int(np.argmin(np.abs(self.angles - (yaw + d * self.step))))
        classes = _scored_classes(self.rng, len(self.shifts), c, self.candidates)
        cands = np.stack([np.roll(cur, s, axis=-1) for s in self.shifts[classes]])
        label = int(np.searchsorted(classes, c))
        return torch.from_numpy(prev), torch.from_numpy(cands), torch.tensor(label)


def _scored_classes(rng, n: int, c: int, k: int | None) -> np.ndarray:
    """The classes a sample scores: all, or k of them: the true class c, its two neighbours on
    each side (they shape the window estimate of Eqs. 14-15) and random others."""
    classes = np.arange(n)
    if k is None:
        return classes
    near = classes[max(c - 2, 0) : c + 3]
    rest = rng.permutation(np.setdiff1d(classes, near))
    return np.sort(np.r_[near, rest][:k])


AXES = {"x": (0, rot_x), "y": (1, rot_y)}


class TiltClassDataset(Dataset):
    """Samples (M_{n-1}, candidates [K, 3, rings, cols], class) for the roll (x) or pitch (y)
    classifier (Sec. III-C): each candidate is scan n's points turned about the axis by the
    class angle and encoded (rotated_encodings, the function the model uses), so no cached
    matrices serve; the points come from load_clouds.

    `uniform_classes` turns both scans by a random common angle about the axis and scan n by a
    further one, so that the target is drawn uniformly over the classes' range (KITTI's roll and
    pitch a sweep are mostly under 0.2 deg, one class) and the tilt of the ground alone does not
    give it away; `candidates` as in YawClassDataset.
    """

    def __init__(
        self,
        clouds: list[Clouds],
        encoder: Encoder,
        axis: str,
        angles_rad: np.ndarray,
        uniform_classes: bool = False,
        candidates: int | None = None,
        seed: int = 0,
    ) -> None:
        if axis not in AXES:
            raise ConfigError(f"a tilt classifier's axis is x or y, found {axis!r}")
        if candidates is not None and not 2 <= candidates <= len(angles_rad):
            raise ConfigError(f"classifier candidates must be in 2..{len(angles_rad)}")
        self.clouds, self.encoder, self.axis = clouds, encoder, axis
        self.angles = np.asarray(angles_rad, dtype=np.float64)
        step = self.angles[1] - self.angles[0]
        self.range = (self.angles[0] - step / 2, self.angles[-1] + step / 2)
        self.uniform, self.candidates = uniform_classes, candidates
        self.rng = np.random.default_rng(seed)
        self.index = [(i, f) for i, c in enumerate(clouds) for f in range(1, len(c))]

    def __len__(self) -> int:
        return len(self.index)

    def __getitem__(self, k: int) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        i, f = self.index[k]
        c = self.clouds[i]
        (prev_xyz, *prev_rest), (xyz, intensity, ring) = c.scan(f - 1), c.scan(f)
        R = c.motion[f][:3, :3]
        j, rot = AXES[self.axis]
        if self.uniform:
            # Both sensors turned by Q (so a level ground tells nothing) and sensor n by D more,
            # chosen so that the target is uniform: points p -> Q^T p and (Q D)^T p, and the
            # motion R -> Q^T R Q D.
            Q = rot(self.rng.uniform(*self.range))
            R = Q.T @ R @ Q
            D = rot(self.rng.uniform(*self.range) - so3_log(R)[j])
            prev_xyz = np.asarray(prev_xyz, dtype=np.float64) @ Q
            xyz, R = np.asarray(xyz, dtype=np.float64) @ (Q @ D), R @ D
        prev = self.encoder.encode(prev_xyz, *prev_rest)
        label = int(np.argmin(np.abs(self.angles - so3_log(R)[j])))
        classes = _scored_classes(self.rng, len(self.angles), label, self.candidates)
        cands = rotated_encodings(
            self.encoder, xyz, intensity, ring, self.axis, self.angles[classes]
        )
        label = int(np.searchsorted(classes, label))
        return torch.from_numpy(prev), torch.from_numpy(cands), torch.tensor(label)


__all__ = [
    "Clouds",
    "PairDataset",
    "Sequence",
    "TiltClassDataset",
    "YawClassDataset",
    "encode_log",
    "load_clouds",
    "load_encoded",
    "log_ring_count",
    "save_encoded",
    "motion_targets",
    "synthetic_sequence",
]
