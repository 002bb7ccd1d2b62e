# SPDX-License-Identifier: MIT
"""train(config) -> summary: the paper's networks on cached encodings, also under torchrun.

Per epoch: a CSV row of losses and validation errors, checkpoints last.pt and best.pt (weights,
network config, encoder settings, metadata), with optim.ema_decay also ema.pt and ema_best.pt (the
moving average of the weights, now and at its best epoch); `resume: true` continues from last.pt
(and ema.pt). Only rank 0 writes files.
The split is by sequence, as in the paper (KITTI 00-07 train, 08-10 validation).
"""

from __future__ import annotations

import csv
import hashlib
import json
import logging
import math
import random
import time
from dataclasses import replace
from pathlib import Path
from typing import Literal

import numpy as np
import torch
import yaml
from pydantic import BaseModel, ConfigDict, Field
from torch.nn.parallel import DistributedDataParallel
from torch.optim.swa_utils import AveragedModel, get_ema_multi_avg_fn
from torch.utils.data import DataLoader, DistributedSampler, Subset

from cnnslam.config import read_yaml_mapping, validate
from cnnslam.errors import ConfigError
from cnnslam.geometry import step_motions
from cnnslam.io.atomic import atomic_write
from cnnslam.lidar.encoded_set import ENCODED_SUFFIX, encoded_settings
from cnnslam.lidar.encoding import Encoder
from cnnslam.nn.checkpoint import build_network, load_checkpoint, load_weights, save_checkpoint
from cnnslam.nn.classification import AXIS_NAMES, Comparator, window_estimate
from cnnslam.nn.parts import gaussian_nll
from cnnslam.nn.regression import OUTPUTS
from cnnslam.runtime import reuse_large_blocks
from cnnslam.training import distributed
from cnnslam.training.datasets import (
    Clouds,
    PairDataset,
    Refine,
    Sequence,
    TiltClassDataset,
    YawClassDataset,
    encode_log,
    first_pass_errors,
    load_clouds,
    load_encoded,
    log_ring_count,
    synthetic_sequence,
)

log = logging.getLogger(__name__)


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid")


class NetworkSection(_Section):
    kind: Literal["t", "R", "Rt", "classifier"] = "t"
    n_previous: int = 1  # N (Sec. III-B)
    channels: list[int] = [16, 32, 64]
    extra_convs: int = 0  # regression: residual convolutions after the CNN part's last pooling
    mid_convs: int = 0  # regression: residual convolutions before its last convolution
    hidden: int = 128  # units of the fully connected layer
    fc_rank: int = 0  # > 0: the first FC layer as a rank-fc_rank product (a smaller model)
    dropout: float = 0.2
    batch_norm: bool = False  # BatchNorm in the CNN part (regression networks)
    # Classifier only (Sec. III-C): axis and classes over [-max_deg, max_deg].
    axis: Literal["x", "y", "z"] = "z"
    max_deg: float = 5.7
    n_classes: int = 57
    sectors: int = 1  # azimuth sectors pooled apart before scoring (1: one global mean)


class EncodingSection(_Section):
    n_rings: int | None = None  # None: from the first training log (16/32/64/128)
    resolution_deg: float = 1.0  # R (0.2 for the classifier)
    height_norm_m: float = 3.0
    min_depth_m: float = 1.0


class SyntheticSection(_Section):
    train_sequences: int = 3
    val_sequences: int = 1
    frames: int = 40
    n_rings: int = 16


class DataSection(_Section):
    root: str = "data/sim"  # logs below are relative to it
    train: list[str] = [f"{i:02d}.mcap" for i in range(8)]
    val: list[str] = ["08.mcap", "09.mcap", "10.mcap"]
    cache_dir: str = "data/cache"  # encoded matrices (.npy) per log and encoder settings
    synthetic: SyntheticSection | None = None  # set: random in-memory worlds instead of logs
    augment_yaw_deg: float = 0.0  # random column shift of every sample, up to this many degrees
    augment_mirror_prob: float = 0.0  # share of samples reflected left-right (y -> -y)
    augment_intensity_gain: float = 1.0  # intensity of a sample times [1/g, g] (log-uniform)
    augment_intensity_drop_prob: float = 0.0  # share of samples with the intensity zeroed
    augment_world_scale: float = 1.0  # the world (and the translation) times [1/w, w]
    # Set (regression, kind t): train the refining CNN-t. The older frames of each sample are
    # warped into the current one by the true motion with an error (datasets.Refine): per axis
    # N(0, refine_sigma_m) metres a step plus refine_rel times the step, one draw a sample.
    refine_sigma_m: list[float] | None = Field(None, min_length=3, max_length=3)
    refine_rel: float = Field(0.0, ge=0.0)
    # A CNN-t checkpoint: its own errors on each drive (datasets.first_pass_errors) are added
    # to the draws, so the refiner learns the errors it will be shown (worlds it never saw).
    refine_first_pass: str | None = None
    # How a warped cell finds its ring (Encoder.warp): "ring" keeps it, "elevation" takes the
    # ring nearest its new elevation. Recorded in the checkpoint for the pipeline.
    refine_warp: Literal["ring", "elevation"] = "ring"
    # Classifiers only (YawClassDataset, TiltClassDataset): targets drawn uniformly over the
    # classes by turning the scans, and the candidates scored per sample (None: all classes).
    classifier_uniform_classes: bool = False
    classifier_candidates: int | None = None
    # Regression: each training sequence also read every k-th frame for each k here (its k
    # offsets, the motions composed), so the steps between the frames paired are k times longer.
    strides: list[int] = Field([1], min_length=1)


class OptimSection(_Section):
    epochs: int = 20
    batch_size: int = 16  # per process
    lr: float = 1e-3
    weight_decay: float = 1e-5
    loss: Literal["nll", "mse"] = "nll"  # nll learns the per-output variance
    mse_warmup_epochs: int = 1  # plain L2 on the mean first: NLL is unstable from random init
    grad_clip: float = 10.0
    max_steps_per_epoch: int | None = None  # bound an epoch on long logs (random subset)
    max_val_samples: int | None = None  # evenly spaced validation subset (None: all)
    lr_schedule: Literal["constant", "cosine"] = "constant"  # cosine: to lr_min over all steps
    lr_min: float = 1e-5
    bn_batches: int = 50  # BatchNorm statistics re-estimated on this many batches an epoch
    max_minutes: float | None = None  # wall budget: the epoch running when it is spent is the last
    # > 0: an exponential moving average of the weights, updated every step with this decay,
    # BatchNorm re-estimated under it, validated (CSV columns ema_*) and written as ema.pt.
    ema_decay: float = Field(0.0, ge=0.0, lt=1.0)
    # What best.pt (and ema_best.pt) is chosen on: the validation loss (the NLL), or the mean
    # translation error in metres (a network trained on MSE has no calibrated variance).
    select: Literal["val_loss", "val_t_err_m"] = "val_loss"
    # > 0 (translation): each sample's loss weighted by (1 + c) / (|t| + c), |t| its true step
    # in metres and c this value. The KITTI metric counts the error per metre driven, so a slow
    # step's error weighs more there than under a plain mean over the frames; a 1 m step keeps
    # weight 1, c keeps a stop's weight finite.
    distance_weight_m: float = Field(0.0, ge=0.0)


class OutputSection(_Section):
    dir: str = "runs/train"
    resume: bool = False
    progress: bool = False  # tqdm bar on rank 0


class TrainConfig(_Section):
    network: NetworkSection = NetworkSection()
    encoding: EncodingSection = EncodingSection()
    data: DataSection = DataSection()
    optim: OptimSection = OptimSection()
    output: OutputSection = OutputSection()
    seed: int = 0
    # A checkpoint whose CNN part (the shared convolutions, Sec. III-B) starts this network; the
    # fully connected head starts fresh (its size depends on N).
    init_cnn_from: str | None = None
    # A checkpoint of this same architecture whose whole network starts this run (fine-tuning a
    # shipped model; the optimiser and schedule start fresh).
    init_from: str | None = None
    threads: int = 2  # torch threads per process
    device: str = "cpu"


def load_train_config(config: dict | str | Path | TrainConfig) -> TrainConfig:
    """A training config from a YAML path, a dict or a TrainConfig."""
    if isinstance(config, TrainConfig):
        return config
    where = "train config"
    if isinstance(config, (str, Path)):
        where = str(config)
        config = read_yaml_mapping(config, "training config")
    return validate(TrainConfig, config, where)


def _seed(seed: int) -> None:
    random.seed(seed)
    np.random.seed(seed)
    torch.manual_seed(seed)


def _encoder(cfg: TrainConfig) -> Encoder:
    e = cfg.encoding
    if cfg.data.synthetic is not None:
        rings = e.n_rings or cfg.data.synthetic.n_rings
    else:
        first = _expand(Path(cfg.data.root), cfg.data.train[:1], "train")[0]
        rings = e.n_rings or (
            encoded_settings(first)["n_rings"] if _is_encoded(first) else log_ring_count(first)
        )
    return Encoder(rings, e.resolution_deg, e.height_norm_m, e.min_depth_m)


def _sequences(
    cfg: TrainConfig, enc: Encoder, info: distributed.DistInfo
) -> tuple[list[Sequence], list[Sequence]]:
    d = cfg.data
    if d.synthetic is not None:
        s = d.synthetic

        def mk(k: int) -> Sequence:
            return synthetic_sequence(s.frames, enc, seed=cfg.seed * 1000 + k, name=f"syn{k}")

        n = s.train_sequences
        return [mk(k) for k in range(n)], [mk(n + k) for k in range(s.val_sequences)]
    root = Path(d.root)
    paths = _expand(root, d.train, "train"), _expand(root, d.val, "val")
    missing = [str(p) for p in paths[0] + paths[1] if not p.is_file()]
    if missing:
        raise ConfigError(f"training logs not found: {', '.join(missing[:3])}")
    # Rank 0 encodes and caches; the others read its cache afterwards.
    if info.is_main:
        for p in paths[0] + paths[1]:
            if not _is_encoded(p):
                encode_log(p, enc, d.cache_dir)
    distributed.barrier(info)

    def load(p: Path) -> Sequence:
        if _is_encoded(p):
            return load_encoded(p, enc)
        return encode_log(p, enc, d.cache_dir)

    return [load(p) for p in paths[0]], [load(p) for p in paths[1]]


def strided(seqs: list[Sequence], strides: list[int]) -> list[Sequence]:
    """The sequences read every k-th frame, from each of the k offsets, for each stride k
    (data.strides): views of the same frames, the motion between them composed."""
    if any(k < 1 for k in strides):
        raise ConfigError(f"data.strides must be >= 1, got {strides}")
    out = []
    for q in seqs:
        poses = _poses(q.motion)
        for k in strides:
            for o in range(k):
                if len(range(o, len(q), k)) >= 2:
                    name = q.name if k == 1 else f"{q.name}:{k}+{o}"
                    out.append(Sequence(name, q.images[o::k], step_motions(poses[o::k])))
    return out


def _poses(motion: np.ndarray) -> np.ndarray:
    """The poses of a sequence in its first frame, from the motion of each in the one before."""
    poses = np.empty_like(motion)
    poses[0] = np.eye(4)
    for f in range(1, len(motion)):
        poses[f] = poses[f - 1] @ motion[f]
    return poses


def _tilt(cfg: TrainConfig) -> bool:
    """A roll or pitch classifier: it trains from the logs' points, not from matrices."""
    return cfg.network.kind == "classifier" and cfg.network.axis != "z"


def _clouds(
    cfg: TrainConfig, enc: Encoder, info: distributed.DistInfo
) -> tuple[list[Clouds], list[Clouds]]:
    d = cfg.data
    if d.synthetic is not None:
        raise ConfigError("a roll or pitch classifier trains from logs, not data.synthetic")
    root = Path(d.root)
    paths = _expand(root, d.train, "train"), _expand(root, d.val, "val")
    for p in paths[0] + paths[1]:
        if _is_encoded(p):
            raise ConfigError(
                f"{p}: a roll or pitch classifier re-encodes every candidate from the points, "
                "so it trains from logs (MCAP, KITTI), not from encoded matrices"
            )
        if not p.is_file() and not p.is_dir():
            raise ConfigError(f"training log not found: {p}")
    if info.is_main:  # rank 0 caches the points, the others read its cache
        for p in paths[0] + paths[1]:
            load_clouds(p, d.cache_dir)
    distributed.barrier(info)
    return [load_clouds(p, d.cache_dir) for p in paths[0]], [
        load_clouds(p, d.cache_dir) for p in paths[1]
    ]


def _is_encoded(p: Path) -> bool:
    return p.name.endswith(ENCODED_SUFFIX)


def _expand(root: Path, entries: list[str], what: str) -> list[Path]:
    """Entries relative to root; glob patterns (e.g. enc/*.images.npy) expand, sorted."""
    out: list[Path] = []
    for e in entries:
        if any(ch in e for ch in "*?["):
            hits = sorted(root.glob(e))
            if not hits:
                raise ConfigError(f"data.{what}: pattern {e!r} matches nothing under {root}")
            out += hits
        else:
            out.append(root / e)
    return out


def _net_config(cfg: TrainConfig, enc: Encoder) -> dict:
    n = cfg.network
    common = {"n_rings": enc.n_rings, "cols": enc.cols, "channels": list(n.channels)}
    if n.kind == "classifier":
        return {
            "kind": "classifier",
            "axis": n.axis,
            "max_deg": n.max_deg,
            "n_classes": n.n_classes,
            "sectors": n.sectors,
            **common,
        }
    return {
        "kind": n.kind,
        "n_previous": n.n_previous,
        "extra_convs": n.extra_convs,
        "mid_convs": n.mid_convs,
        "hidden": n.hidden,
        "fc_rank": n.fc_rank,
        "dropout": n.dropout,
        "batch_norm": n.batch_norm,
        **common,
    }


def state_sha256(net: torch.nn.Module) -> str:
    """Hash of the weights, to compare processes or runs."""
    h = hashlib.sha256()
    for k, v in sorted(getattr(net, "module", net).state_dict().items()):
        h.update(k.encode())
        h.update(v.detach().cpu().contiguous().numpy().tobytes())
    return h.hexdigest()


def train(config: dict | str | Path | TrainConfig, callback=None) -> dict:
    """Train the configured network; returns a summary (losses, errors, checkpoint paths).

    callback(epoch, row) is called on rank 0 after every epoch with that epoch's CSV row.
    """
    cfg = load_train_config(config)
    info = distributed.setup(cfg.device)
    try:
        summary = _train(cfg, info, callback)
        # Every rank done before any leaves: gloo aborts a process (SIGABRT) whose peer closes
        # the connection while it is still inside a collective or the group's teardown.
        distributed.barrier(info)
        return summary
    finally:
        distributed.teardown(info)


def _train(cfg: TrainConfig, info: distributed.DistInfo, callback) -> dict:
    torch.set_num_threads(cfg.threads)
    reuse_large_blocks()  # half a CPU step's time went to page faults without it
    _seed(cfg.seed)
    enc = _encoder(cfg)
    train_seqs, val_seqs = (_clouds if _tilt(cfg) else _sequences)(cfg, enc, info)
    if cfg.data.strides != [1]:
        train_seqs = strided(train_seqs, cfg.data.strides)
    _seed(cfg.seed)  # the same initial weights on every rank and every run
    net = build_network(_net_config(cfg, enc)).to(info.device)
    classifier = isinstance(net, Comparator)
    train_ds, val_ds = _datasets(cfg, net, enc, train_seqs, val_seqs)
    if len(train_ds) == 0:
        raise ConfigError("training data holds no samples (sequences shorter than N + 1)")
    opt = torch.optim.Adam(net.parameters(), lr=cfg.optim.lr, weight_decay=cfg.optim.weight_decay)
    out = Path(cfg.output.dir)
    fresh = not (cfg.output.resume and (out / "last.pt").is_file())
    if cfg.init_from and cfg.init_cnn_from:
        raise ConfigError("init_from and init_cnn_from: give one of them")
    if cfg.init_cnn_from and fresh:
        _init_cnn(net, cfg.init_cnn_from)
    if cfg.init_from and fresh:
        _init_all(net, cfg.init_from)
    start, best, history = _resume(cfg, net, opt, out)
    ema = _ema(cfg, net, out, resumed=start > 0)
    ema_best = min((h.get("ema_score", math.inf) for h in history), default=math.inf)
    t_begin = time.perf_counter()
    model = net
    if info.enabled:
        ids = [info.local_rank] if info.device.startswith("cuda") else None
        model = DistributedDataParallel(net, device_ids=ids)
    gen = torch.Generator().manual_seed(cfg.seed)
    sampler = None
    if info.enabled:
        sampler = DistributedSampler(train_ds, info.world_size, info.rank, True, cfg.seed)
    batch = cfg.optim.batch_size
    drop_last = len(train_ds) > batch
    loader = DataLoader(
        train_ds,
        batch,
        shuffle=sampler is None,
        sampler=sampler,
        generator=gen,
        drop_last=drop_last,
    )
    for epoch in range(start, cfg.optim.epochs):
        if sampler is not None:
            sampler.set_epoch(epoch)
        gen.manual_seed(cfg.seed + epoch)
        t0 = time.perf_counter()
        use_nll = cfg.optim.loss == "nll" and epoch >= cfg.optim.mse_warmup_epochs
        tr = _run_epoch(cfg, model, net, ema, loader, opt, use_nll, classifier, info, epoch)
        bn_batches = cfg.optim.bn_batches
        recalibrate_batch_norm(net, train_ds, bn_batches, batch, epoch)
        va = _validate(cfg, net, val_ds, classifier, info)
        if ema is not None:
            recalibrate_batch_norm(ema.module, train_ds, bn_batches, batch, epoch)
            ema_va = _validate(cfg, ema.module, val_ds, classifier, info)
            va.update({f"ema_{k}": v for k, v in ema_va.items()})
        row = {"epoch": epoch + 1, "seconds": round(time.perf_counter() - t0, 2), **tr, **va}
        history.append(row)
        spent = (time.perf_counter() - t_begin) / 60.0
        last_epoch = cfg.optim.max_minutes is not None and spent >= cfg.optim.max_minutes
        # Select on validation; without validation logs, on training loss.
        score = va.get(cfg.optim.select, math.inf)
        score = score if math.isfinite(score) else tr["train_loss"]
        row["score"] = score
        improved = score < best
        best = min(best, score)
        ema_improved = False
        if ema is not None:
            row["ema_score"] = va.get(f"ema_{cfg.optim.select}", math.inf)
            ema_improved = row["ema_score"] < ema_best
            ema_best = min(ema_best, row["ema_score"])
        if info.is_main:
            _write_epoch(cfg, net, ema, enc, opt, out, row, history, (improved, ema_improved))
            if callback is not None:
                callback(epoch, row)
        log.info("epoch %d: %s", epoch + 1, row)
        if last_epoch:
            log.info("training budget of %.1f min spent after epoch %d", spent, epoch + 1)
            break
    summary = {
        "epochs": len(history),
        "history": history,
        "best_score": best,  # validation loss (training loss without validation logs)
        "best": str(out / "best.pt"),
        "last": str(out / "last.pt"),
        "csv": str(out / "losses.csv"),
        "encoder": enc.settings.to_dict(),
        "train_samples": len(train_ds),
        "val_samples": len(val_ds),
        "weights_sha256": state_sha256(net),
        "rank": info.rank,
        "world_size": info.world_size,
    }
    return summary


def _init_cnn(net, path: str) -> None:
    """Copy the CNN part's weights (and BatchNorm statistics) of checkpoint `path` into net:
    a regression network's `cnn`, a classifier's convolutions (all but its scoring layers)."""
    ckpt = load_checkpoint(path)
    own = net.state_dict()
    prefixes = ("first", "rest.") if isinstance(net, Comparator) else ("cnn.",)
    part = {k: v for k, v in ckpt.state_dict.items() if k.startswith(prefixes)}
    mine = {k for k in own if k.startswith(prefixes)}
    if set(part) != mine or any(part[k].shape != own[k].shape for k in part):
        raise ConfigError(f"init_cnn_from {path}: its CNN part is not this network's")
    net.load_state_dict({**own, **{k: v.to(own[k].dtype) for k, v in part.items()}})
    log.info("CNN part initialised from %s", path)


def _init_all(net, path: str) -> None:
    """Every weight of checkpoint `path` (the same architecture) into net."""
    ckpt = load_checkpoint(path)

    def arch(d: dict) -> dict | None:
        # Fields a file predates (fc_rank) take their defaults; dropout holds no weights.
        try:
            full = json.loads(json.dumps(type(net.config)(**d).to_dict()))
        except (TypeError, ValueError):
            return None
        return {k: v for k, v in full.items() if k != "dropout"}

    mine = arch(net.config.to_dict())
    if arch(ckpt.net_config) != mine:
        raise ConfigError(
            f"init_from {path}: its network {ckpt.net_config} is not this config's "
            f"{net.config.to_dict()}"
        )
    own = net.state_dict()
    load_weights(net, {k: v.to(own[k].dtype) for k, v in ckpt.state_dict.items()}, path)
    log.info("network initialised from %s", path)


def _datasets(cfg: TrainConfig, net, enc: Encoder, train_seqs, val_seqs):
    if cfg.optim.distance_weight_m > 0 and (
        isinstance(net, Comparator) or net.config.kind not in ("t", "Rt")
    ):
        raise ConfigError("optim.distance_weight_m needs a network with a translation output")
    if isinstance(net, Comparator):
        a, d, axis = net.config.angles_rad(), cfg.data, net.config.axis
        if axis != "z":
            u, k = d.classifier_uniform_classes, d.classifier_candidates
            tr = TiltClassDataset(train_seqs, enc, axis, a, u, k, seed=cfg.seed)
            return tr, TiltClassDataset(val_seqs, enc, axis, a)
        tr = YawClassDataset(
            train_seqs, a, d.classifier_uniform_classes, d.classifier_candidates, seed=cfg.seed
        )
        return tr, YawClassDataset(val_seqs, a)
    scale = net.output_scale().numpy()
    n, kind, d = net.config.n_previous, net.config.kind, cfg.data
    refine = _refine(d, enc)
    first = _first_pass(d.refine_first_pass, refine, enc, (train_seqs, val_seqs))
    tr = PairDataset(
        train_seqs,
        n,
        kind,
        scale,
        d.augment_yaw_deg,
        seed=cfg.seed,
        mirror_prob=d.augment_mirror_prob,
        intensity_gain=d.augment_intensity_gain,
        intensity_drop_prob=d.augment_intensity_drop_prob,
        world_scale=d.augment_world_scale,
        refine=refine,
        first_pass=first[0],
    )
    va = PairDataset(
        val_seqs,
        n,
        kind,
        scale,
        seed=cfg.seed,
        refine=refine and replace(refine, fixed=True),
        first_pass=first[1],
    )
    return tr, va


def _first_pass(path: str | None, refine: Refine | None, enc: Encoder, sets) -> tuple:
    """Per set of sequences, a first-pass CNN-t's errors on each (None without one)."""
    if path is None:
        return (None,) * len(sets)
    if refine is None:
        raise ConfigError("data.refine_first_pass needs data.refine_sigma_m (a refining network)")
    from cnnslam.nn.models import TranslationModel

    model = TranslationModel.load(path)
    if model.settings != enc.settings:
        raise ConfigError(
            f"data.refine_first_pass {path}: it encodes {model.settings.to_dict()}, this "
            f"config {enc.settings.to_dict()}"
        )
    t0 = time.perf_counter()
    out = tuple([first_pass_errors(model, q) for q in seqs] for seqs in sets)
    errs = np.concatenate([e[1:] for e in out[0]]) if out[0] else np.zeros((0, 3))
    log.info(
        "first-pass errors of %s on %d drives in %.0f s: mean %s, std %s m",
        path, sum(len(o) for o in out), time.perf_counter() - t0,
        np.round(errs.mean(0), 4), np.round(errs.std(0), 4),
    )  # fmt: skip
    return out


def _refine(d: DataSection, enc: Encoder) -> Refine | None:
    if d.refine_sigma_m is None:
        if d.refine_rel > 0 or d.refine_warp != "ring":
            raise ConfigError("data.refine_rel and data.refine_warp need data.refine_sigma_m")
        return None
    sigma = np.asarray(d.refine_sigma_m, dtype=np.float64)
    return Refine(enc, sigma, d.refine_rel, by_elevation=d.refine_warp == "elevation")


@torch.no_grad()
def recalibrate_batch_norm(net, dataset, batches: int, batch_size: int, seed: int = 0) -> None:
    """Replace BatchNorm's running statistics by their plain average over `batches` training
    batches under the final weights: the running (momentum) averages lag the weights, so that
    eval mode would read another network than the one trained. Every rank draws the same
    batches."""
    bns = [m for m in net.modules() if isinstance(m, torch.nn.modules.batchnorm._BatchNorm)]
    if not bns or batches <= 0 or len(dataset) == 0:
        return
    saved = [m.momentum for m in bns]
    for m in bns:
        m.reset_running_stats()
        m.momentum = None  # cumulative average
    gen = torch.Generator().manual_seed(10_000 + seed)
    # Fewer samples than a batch still give one batch: none would leave the statistics reset.
    drop_last = len(dataset) > batch_size
    loader = DataLoader(dataset, batch_size, shuffle=True, generator=gen, drop_last=drop_last)
    was_training = net.training
    net.train()
    device = next(net.parameters()).device
    for k, batch in enumerate(loader):
        if k >= batches:
            break
        if len(batch) == 2:  # regression: (frames, target)
            net(batch[0].to(device))
        else:  # classifier: (previous, candidates, class)
            net(batch[0].to(device), batch[1].to(device))
    for m, mom in zip(bns, saved, strict=True):
        m.momentum = mom
    net.train(was_training)


def distance_weights(t_m: torch.Tensor, c_m: float) -> torch.Tensor:
    """(1 + c) / (|t| + c) for true steps t_m [B, 3] in metres (OptimSection.distance_weight_m)."""
    return (1.0 + c_m) / (torch.linalg.vector_norm(t_m, dim=1) + c_m)


def _loss(
    model,
    batch,
    use_nll: bool,
    classifier: bool,
    device: str,
    distance_weight_m: float = 0.0,
) -> torch.Tensor:
    if classifier:
        prev, cands, cls = (b.to(device) for b in batch)
        return torch.nn.functional.cross_entropy(model(prev, cands), cls)
    x, y = (b.to(device) for b in batch)
    mean, log_var = model(x)
    w = None
    if distance_weight_m > 0:
        net = getattr(model, "module", model)  # DistributedDataParallel wraps the network
        t = (y / net.output_scale().to(y.device))[:, OUTPUTS["t"]]  # the t outputs come first
        w = distance_weights(t, distance_weight_m)[:, None]
    if use_nll:
        loss = gaussian_nll(mean, log_var, y, w)
    else:
        # L2 warm-up also moves log_var towards the residual (detached), so NLL starts sensibly.
        resid = (y - mean).detach() ** 2
        sq = (y - mean) ** 2
        loss = (sq if w is None else sq * w).mean()
        loss = loss + 0.1 * ((log_var - torch.log(resid + 1e-6)) ** 2).mean()
    return loss


def _ema(cfg: TrainConfig, net, out: Path, resumed: bool) -> AveragedModel | None:
    """The moving average of net's weights (optim.ema_decay), from ema.pt when resuming."""
    if not cfg.optim.ema_decay:
        return None
    ema = AveragedModel(net, multi_avg_fn=get_ema_multi_avg_fn(cfg.optim.ema_decay))
    if resumed and (out / "ema.pt").is_file():
        load_weights(ema.module, load_checkpoint(out / "ema.pt").state_dict, str(out / "ema.pt"))
        ema.n_averaged.fill_(1)  # averaging on, not restarting from the current weights
    return ema


def _run_epoch(cfg, model, net, ema, loader, opt, use_nll, classifier, info, epoch) -> dict:
    model.train()
    total, count = 0.0, 0
    batches = loader
    if cfg.output.progress and info.is_main:
        from tqdm import tqdm  # optional progress bar, trainer only

        batches = tqdm(loader, desc=f"epoch {epoch + 1}", leave=False)
    o = cfg.optim
    per_epoch = min(len(loader), o.max_steps_per_epoch or len(loader))
    for step, batch in enumerate(batches):
        if o.max_steps_per_epoch and step >= o.max_steps_per_epoch:
            break
        if o.lr_schedule == "cosine":
            frac = (epoch * per_epoch + step) / max(o.epochs * per_epoch, 1)
            lr = o.lr_min + 0.5 * (o.lr - o.lr_min) * (1 + math.cos(math.pi * frac))
            for g in opt.param_groups:
                g["lr"] = lr
        loss = _loss(model, batch, use_nll, classifier, info.device, o.distance_weight_m)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(net.parameters(), cfg.optim.grad_clip)
        opt.step()
        if ema is not None:
            ema.update_parameters(net)
        total += float(loss.detach())
        count += 1
    return {"train_loss": distributed.all_reduce_mean(total / max(count, 1), info)}


@torch.no_grad()
def _validate(cfg, net, ds, classifier, info) -> dict:
    """Validation loss and errors in physical units (every rank computes the full set)."""
    net.eval()
    if len(ds) == 0:
        return {"val_loss": math.inf}
    k = cfg.optim.max_val_samples
    if k is not None and len(ds) > k:
        ds = Subset(ds, np.linspace(0, len(ds) - 1, k).round().astype(int).tolist())
    loader = DataLoader(ds, cfg.optim.batch_size, shuffle=False)
    losses, errs, sig, hits = [], [], [], 0
    for batch in loader:
        if classifier:
            prev, cands, cls = (b.to(info.device) for b in batch)
            logits = net(prev, cands)
            losses.append(float(torch.nn.functional.cross_entropy(logits, cls)) * len(cls))
            hits += int((logits.argmax(1) == cls).sum())
            a = net.config.angles_rad()
            probs = torch.softmax(logits.float(), 1).cpu().numpy()
            for p, c in zip(probs, cls.tolist(), strict=True):
                errs.append(abs(window_estimate(p, a, 3)[0] - a[c]))
            continue
        x, y = (b.to(info.device) for b in batch)
        mean, log_var = net(x)
        losses.append(float(gaussian_nll(mean, log_var, y)) * len(y))
        scale = net.output_scale().to(mean.device)
        errs.append(((mean - y) / scale).cpu().numpy())
        sig.append((torch.exp(0.5 * log_var) / scale).cpu().numpy())
    row = {"val_loss": sum(losses) / len(ds)}
    if classifier:
        row["val_accuracy"] = hits / len(ds)
        # W = 3 estimate against the true class centre (the quantisation itself is not counted).
        row[f"val_{AXIS_NAMES[net.config.axis]}_err_deg"] = float(np.degrees(np.mean(errs)))
        return row
    e, s = np.concatenate(errs), np.concatenate(sig)
    kind = net.config.kind
    if "t" in kind:
        row["val_t_err_m"] = float(np.linalg.norm(e[:, :3], axis=1).mean())
        row["val_t_sigma_m"] = float(np.linalg.norm(s[:, :3], axis=1).mean())
    if "R" in kind:
        r = e[:, -3:]
        row["val_r_err_deg"] = float(np.degrees(np.linalg.norm(r, axis=1).mean()))
    return row


def _resume(cfg: TrainConfig, net, opt, out: Path) -> tuple[int, float, list]:
    last = out / "last.pt"
    if not (cfg.output.resume and last.is_file()):
        return 0, math.inf, []
    ckpt = load_checkpoint(last)
    load_weights(net, ckpt.state_dict, str(last))
    if ckpt.optimizer is not None:
        opt.load_state_dict(ckpt.optimizer)
    meta = ckpt.meta
    log.info("resuming from %s after epoch %d", last, meta.get("epoch", 0))
    return (
        int(meta.get("epoch", 0)),
        float(meta.get("best_score", math.inf)),
        meta.get("history", []),
    )


def _write_epoch(cfg, net, ema, enc, opt, out: Path, row, history, improved) -> None:
    """The epoch's checkpoints; improved: (the network, its moving average) beat their best."""
    out.mkdir(parents=True, exist_ok=True)
    best = min(h["score"] for h in history)
    meta = {
        "epoch": row["epoch"],
        "best_score": best,
        "history": history,
        "train_config": cfg.model_dump(mode="json"),
        "seed": cfg.seed,
    }
    save_checkpoint(out / "last.pt", net, enc.settings.to_dict(), meta, opt.state_dict())
    if improved[0]:
        save_checkpoint(out / "best.pt", net, enc.settings.to_dict(), meta)
    if ema is not None:
        meta = {**meta, "ema_decay": cfg.optim.ema_decay}
        save_checkpoint(out / "ema.pt", ema.module, enc.settings.to_dict(), meta)
        if improved[1]:
            save_checkpoint(out / "ema_best.pt", ema.module, enc.settings.to_dict(), meta)
    keys = list(dict.fromkeys(k for h in history for k in h))
    with atomic_write(out / "losses.csv") as f:
        w = csv.DictWriter(f, fieldnames=keys, lineterminator="\n")
        w.writeheader()
        w.writerows(history)
    with atomic_write(out / "train_config.yaml") as f:
        yaml.safe_dump(cfg.model_dump(mode="json"), f, sort_keys=False)


def main(argv: list[str] | None = None) -> int:
    """`python -m cnnslam.training.trainer CONFIG` (as `cnnslam train`), for `torchrun -m`."""
    import argparse
    import json

    ap = argparse.ArgumentParser(description="Train a network of the paper from a YAML recipe.")
    ap.add_argument("config", help="training YAML, e.g. recipes/cnn_t/01_base.yaml")
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(name)s: %(message)s")
    summary = train(args.config)
    summary.pop("history")
    log.info("summary: %s", json.dumps(summary))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
