# SPDX-License-Identifier: MIT
"""adapt(logs) -> a CNN-t fine-tuned on the user's own, unlabelled logs.

Each log is mapped with the registration-refined odometry (or its results folder is reused); its
optimised poses are the labels: the motion of scan n in scan n-1, inv(T_{n-1}) T_n, the target of
the paper's CNN-t (Sec. III-B). The scans are encoded once into a cache on disk, each log split
by time into a trained part, a validation part and a held-out end, and the shipped CNN-t (then
its refiner, on the adapted network's own errors) is fine-tuned on the trained parts by the
trainer. The network written is the epoch, raw or its moving average of the weights, with the
lowest error on the validation parts; the held-out frames only measure, never choose.

Everything lands in a work folder, each piece written when complete, so the same command run
again after an interruption continues: mapped logs and encodings are reused, training resumes
from its last epoch with what is left of the time budget.
"""

from __future__ import annotations

import hashlib
import json
import logging
import math
import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from cnnslam.errors import ConfigError, InputError
from cnnslam.geometry import step_motions
from cnnslam.io.atomic import atomic_write
from cnnslam.lidar.encoded_set import encoded_files, is_complete
from cnnslam.lidar.encoding import Encoder, EncoderSettings

log = logging.getLogger(__name__)

RING_COUNTS = (16, 32, 64, 128)
MIN_FRAMES = 20  # fewer leave too little to train on and to hold out
MIN_PATH_M = 5.0  # a log that moves less holds no motion to learn
MOVING_STEP_M = 0.1  # a step longer than this counts as motion (and as a scored frame)
MIN_MOVING_SHARE = 0.2  # at least this share of the steps must move
T_SHARE = 0.75  # of the time budget for the CNN-t; the rest for its refiner
STEPS_PER_EPOCH = 60  # short epochs: the budget ends within a minute, resume loses little
VAL_SHARE = 0.1  # the end of each log's trained part chooses the epoch written
EMA_DECAY = 0.99  # a step's weight in the moving average of the weights (about 100 steps)
# The CNN-t also learns from frames two apart: a user's few drives hold few fast steps, and a
# network short of them reads fast steps short and slow ones long (t_err 6-14 % on unseen drives).
STRIDES = [1, 2]


@dataclass
class AdaptResult:
    """What adapt did, as stored in the checkpoint's record and printed by the CLI."""

    model: str
    refiner: str | None
    n_rings: int
    logs: list = field(default_factory=list)  # per log: name, frames, trained, held out, path
    minutes: float = 0.0  # training minutes spent (both networks, resumed runs included)
    held_out: dict = field(default_factory=dict)  # frames, before, after (error figures)
    chosen: dict = field(default_factory=dict)  # the CNN-t's epoch chosen on validation (_chosen)

    def format(self) -> str:
        b, a, c = self.held_out["before"], self.held_out["after"], self.chosen
        lines = [
            f"adapted {self.model} on {len(self.logs)} log(s), {self.n_rings} beams, "
            f"{sum(x['trained'] for x in self.logs)} frames, {self.minutes:.1f} min of training"
            + (f"; refiner {self.refiner}" if self.refiner else "; no refiner"),
            f"chosen: epoch {c['epoch']} of {c['epochs']} ({c['weights']}), validation error "
            f"{c['val_t_err_m']:.3f} m on {c['frames']} frames (the end of each trained part)",
            f"held-out {self.held_out['frames']} frames (last {self.held_out['share']:.0%} of each "
            f"log), per-frame CNN-t error against the refined odometry:",
            f"  before ({b['model']}): median {b['median_pct']:.1f} %, mean {b['mean_m']:.3f} m",
            f"  after:  median {a['median_pct']:.1f} %, mean {a['mean_m']:.3f} m",
        ]
        return "\n".join(lines)


def adapt(
    logs: list[str | Path],
    output: str | Path,
    minutes: float = 10.0,
    map_config=None,
    from_dirs: list[str | Path] | None = None,
    work_dir: str | Path | None = None,
    holdout: float = 0.2,
    base: str | Path | None = None,
    base_refiner: str | Path | None = None,
    refiner: bool = False,
    progress: Callable[[str], Callable[[int, int | None], None]] | None = None,
    threads: int = 2,
    lr: float = 1e-4,
    max_epochs: int | None = None,
) -> AdaptResult:
    """Fine-tune the CNN-t on `logs`; writes `output` and, with refiner (off by default: on
    unseen drives an adapted refiner halved one's t_err and doubled another's), its refiner
    OUTPUT.refine.pt beside it. map_config: the Config the logs are mapped with; from_dirs: one
    results folder of `cnnslam map` per log, reused instead of mapping; progress(label) gives a
    progress(n_done, n_total) callback for mapping and encoding; lr: Adam's learning rate (a
    fine-tuning rate for the shipped networks); max_epochs: a bound on the epochs of each
    network besides the time budget (a run of known length)."""
    from cnnslam.config import Config
    from cnnslam.nn import shipped

    output = Path(output)
    logs = [Path(p) for p in logs]
    if not logs:
        raise ConfigError("adapt needs at least one log")
    if not minutes > 0:
        raise ConfigError(f"--minutes must be > 0, got {minutes}")
    if not 0.05 <= holdout <= 0.5:
        raise ConfigError(f"the held-out share must be 0.05..0.5, got {holdout}")
    if from_dirs and len(from_dirs) != len(logs):
        raise ConfigError(f"--from: one results folder per log ({len(logs)}), got {len(from_dirs)}")
    if output.suffix != ".pt":
        raise ConfigError(f"{output}: expected a checkpoint file name ending in .pt")
    for p in logs:
        if not p.exists():
            raise InputError(f"{p}: log not found")
    cfg = map_config if map_config is not None else Config()
    named = Path(base) if base is not None else None
    base_refiner = Path(base_refiner) if base_refiner is not None else shipped.REFINER
    work = Path(work_dir) if work_dir is not None else output.with_name(output.name + ".work")
    work = work.resolve()  # the trainer's data paths are absolute
    work.mkdir(parents=True, exist_ok=True)
    # The shipped CNN-ts of every beam count encode alike: the 64-beam one's settings
    settings = _base_settings(named or shipped.TRANSLATION)
    drives = []
    for k, path in enumerate(logs):
        results = Path(from_dirs[k]) if from_dirs else _map(path, cfg, work, progress)
        stamps, poses = _labels(path, results)
        drives.append(_encode(path, cfg, stamps, poses, settings, work, holdout, progress))
    rings = {d.n_rings for d in drives}
    if len(rings) > 1:
        raise InputError(
            "the logs come from sensors of different beam counts "
            + ", ".join(f"{d.path.name}: {d.n_rings}" for d in drives)
            + "; adapt one model per sensor"
        )
    n_rings = rings.pop()
    # The shipped starting point of the sensor's beam count, unless one was named
    base = named or shipped.translation_for(n_rings)
    same = n_rings == _base_settings(base).n_rings
    t_out = output
    refinable = same and _base_settings(base_refiner).n_rings == n_rings
    if refiner and not refinable:
        log.warning("no refiner for %d-beam scans: adapting the CNN-t alone", n_rings)
    r_out = output.with_name(output.stem + ".refine.pt") if refiner and refinable else None
    t_minutes = minutes * (T_SHARE if r_out else 1.0)
    t_run = _train_t(drives, work, base, same, t_minutes, threads, lr, max_epochs)
    t_net, t_chosen = _chosen(t_run, drives)
    spent = _spent_minutes(t_run)
    before = _held_out_errors(drives, base if same else None)
    after = _held_out_errors(drives, t_net)
    r_net = r_chosen = None
    if r_out is not None:
        first = work / "first_pass.pt"  # the adapted CNN-t whose errors the refiner learns
        _write_model(t_net, first, {"first_pass": True})
        r_run = _train_refiner(
            drives, work, base_refiner, first, minutes - spent, threads, lr, max_epochs
        )
        r_net, r_chosen = _chosen(r_run, drives)
        spent += _spent_minutes(r_run)
    result = AdaptResult(
        model=str(t_out),
        refiner=None if r_out is None else str(r_out),
        n_rings=n_rings,
        logs=[d.record() for d in drives],
        minutes=round(spent, 4),
        held_out={
            "frames": sum(d.held for d in drives),
            "share": holdout,
            "before": before,
            "after": after,
        },
        chosen=t_chosen,
    )
    record = {
        "logs": result.logs,
        "n_rings": n_rings,
        "sensor": sorted({d.sensor for d in drives}),
        "minutes": result.minutes,
        "held_out": result.held_out,
        "chosen": t_chosen,
        "base": base.name,
        "refiner": None if r_out is None else r_out.name,
        "created": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }
    if r_out is not None:
        r_record = {**record, "chosen": r_chosen, "refiner_of": t_out.name}
        _write_model(r_net, r_out, r_record)
    _write_model(t_net, t_out, record)
    log.info("adapted model written to %s (work files in %s)", t_out, work)
    return result


# Labels ----------------------------------------------------------------------------------------


def _key(*parts) -> str:
    return hashlib.sha1(json.dumps(parts, default=str).encode()).hexdigest()[:10]


def _log_key(path: Path) -> str:
    """A log's identity for the work folder: its path, size and time (a changed log misses)."""
    st = path.stat()  # a folder (rosbag2, KITTI): its own time changes with its files
    return _key(str(path.resolve()), st.st_size, st.st_mtime_ns)


def _map(path: Path, cfg, work: Path, progress) -> Path:
    """The log mapped with the registration-refined odometry into the work folder (reused when
    a complete earlier run of the same log and settings is there)."""
    from cnnslam.pipeline import Mapper

    cfg = cfg.model_copy(deep=True)
    cfg.odometry.registration = True
    cfg.output.write_map = False
    cfg.output.write_picture = False
    out = work / "maps" / f"{path.stem}-{_log_key(path)}-{_key(cfg.model_dump(mode='json'))}"
    done = out / "summary.json"
    if done.is_file() and not json.loads(done.read_text()).get("interrupted", False):
        log.info("labels of %s: reusing %s", path.name, out)
        return out
    bar = progress(f"map {path.name}") if progress else None
    try:
        summary = Mapper(cfg, path, out, progress=bar).run()
    finally:
        if bar is not None and hasattr(bar, "close"):
            bar.close()
    if summary.interrupted:
        raise KeyboardInterrupt  # the mapper kept its part; adapt stops here and resumes later
    if summary.registered is not None and summary.registered < 0.5 * max(summary.scans - 1, 1):
        raise InputError(
            f"{path}: registration accepted only {summary.registered} of {summary.scans - 1} "
            "steps, so its poses are no labels to learn from"
        )
    return out


def _labels(path: Path, results: Path) -> tuple[np.ndarray, np.ndarray]:
    """(stamps_ns, poses) of a results folder, checked for enough frames and motion."""
    from cnnslam.io.trajectory import read_tum

    tum = results / "poses_tum.txt"
    if not tum.is_file():
        raise InputError(f"{results}: no poses_tum.txt (expected a results folder of cnnslam map)")
    stamps_s, poses = read_tum(tum)
    stamps = np.round(stamps_s * 1e9).astype(np.int64)
    if len(poses) < MIN_FRAMES:
        raise InputError(
            f"{path}: {len(poses)} scans, too short to adapt on (at least {MIN_FRAMES})"
        )
    steps = np.linalg.norm(np.diff(poses[:, :3, 3], axis=0), axis=1)
    moving = float(np.mean(steps > MOVING_STEP_M))
    if steps.sum() < MIN_PATH_M or moving < MIN_MOVING_SHARE:
        raise InputError(
            f"{path}: no usable motion ({steps.sum():.1f} m over {len(poses)} scans, "
            f"{moving:.0%} of the steps moving; need {MIN_PATH_M:.0f} m and "
            f"{MIN_MOVING_SHARE:.0%})"
        )
    return stamps, poses


# Encodings -------------------------------------------------------------------------------------


@dataclass
class _Drive:
    """One log's encoded frames in the work folder: trained, validation and held-out parts."""

    path: Path
    stems: tuple[Path, Path, Path]  # train, val, held
    n_rings: int
    frames: int
    val: int
    held: int
    sensor: str

    @property
    def trained(self) -> int:
        return self.frames - self.val - self.held

    def part(self, name: str) -> Path:
        """The encoded frames (.images.npy) of part train, val or held."""
        return encoded_files(self.stems[("train", "val", "held").index(name)])[0]

    def record(self) -> dict:
        return {
            "name": self.path.name,
            "frames": self.frames,
            "trained": self.trained,
            "validation": self.val,
            "held_out": self.held,
            "sensor": self.sensor,
        }


def _split(n: int, holdout: float) -> tuple[int, int]:
    """(validation, held-out) frame counts of an n-frame log; the rest is trained on."""
    held = max(int(round(holdout * n)), 3)
    return max(int(round(VAL_SHARE * (n - held))), 3), held


def _base_settings(base: Path) -> EncoderSettings:
    from cnnslam.nn.checkpoint import load_checkpoint

    ckpt = load_checkpoint(base)
    if ckpt.net_config.get("kind") != "t":
        raise ConfigError(f"{base}: adapt fine-tunes a CNN-t, this checkpoint holds another kind")
    return EncoderSettings(**ckpt.encoder)


def _encode(path, cfg, stamps, poses, settings, work, holdout, progress) -> _Drive:
    """Encode the labelled scans of a log (as the mapper reads them: its topics and rings) into
    two encoded drives on disk, written frame by frame (bounded memory)."""
    from cnnslam.io.registry import open_log
    from cnnslam.lidar.rings import RingFiller

    n = len(stamps)
    val, held = _split(n, holdout)
    bounds = (0, n - val - held, n - held, n)  # train, val, held
    labels = hashlib.sha1(np.ascontiguousarray(poses, dtype=np.float64).tobytes()).hexdigest()
    key = _key(stamps[[0, -1]].tolist(), n, val, held, labels)  # other labels: other files
    stem = work / "encoded" / f"{path.stem}-{_log_key(path)}-{key}"
    stems = tuple(stem.with_name(f"{stem.name}-{k}") for k in ("train", "val", "held"))
    meta_path = stem.with_suffix(".json")
    if all(is_complete(s) for s in stems) and meta_path.is_file():
        m = json.loads(meta_path.read_text())
        return _Drive(path, stems, m["n_rings"], n, val, held, m["sensor"])
    stem.parent.mkdir(parents=True, exist_ok=True)
    order = np.argsort(stamps)
    c = cfg.input
    reader = open_log(path, lidar_topic=c.lidar_topic, imu_topic=c.imu_topic, gt_topic=c.gt_topic)
    fill = RingFiller(c.sensor)
    enc = arrays = None
    found = np.zeros(n, dtype=bool)
    bar = progress(f"encode {path.name}") if progress else None
    try:
        for scan in reader:
            k = _label_of(int(scan.stamp_ns), stamps, order)
            if k is None or found[k] or len(scan) < c.min_points_per_scan:
                continue
            scan = fill(scan)
            if enc is None:
                rings = next((r for r in RING_COUNTS if r >= int(scan.ring.max()) + 1), None)
                if rings is None:
                    raise InputError(f"{path}: scans with {int(scan.ring.max()) + 1} rings")
                enc = Encoder(rings, settings.resolution_deg, settings.height_norm_m,
                              settings.min_depth_m)  # fmt: skip
                arrays = _open_arrays(stems, [int(c) for c in np.diff(bounds)], enc)
            p = int(np.searchsorted(bounds, k, side="right")) - 1
            arrays[p][k - bounds[p]] = enc.encode_scan(scan)
            found[k] = True
            if bar is not None:
                bar(int(found.sum()), n)
    finally:
        if bar is not None and hasattr(bar, "close"):
            bar.close()
        if hasattr(reader, "close"):
            reader.close()
    if not found.all():
        raise InputError(
            f"{path}: {int((~found).sum())} of the {n} labelled scans are not in the log "
            "(the results folder comes from another log?)"
        )
    for a in arrays:
        a.flush()
    sensor = f"{enc.n_rings} beams, rings from {getattr(fill, 'method', None) or 'ring field'}"
    for p, stem_p in enumerate(stems):
        meta = {"encoder": enc.settings.to_dict(), "log": str(path)}
        _finish(stem_p, step_motions(poses[bounds[p] : bounds[p + 1]]), meta)
    with atomic_write(meta_path) as f:
        json.dump({"n_rings": enc.n_rings, "sensor": sensor}, f)
    log.info(
        "encoded %s: %d frames (%d validate, %d held out) in %s",
        path.name, n, val, held, stem.parent,
    )  # fmt: skip
    return _Drive(path, stems, enc.n_rings, n, val, held, sensor)


def _label_of(stamp_ns: int, stamps: np.ndarray, order: np.ndarray) -> int | None:
    """The label whose stamp is within 1 ms of a scan's (TUM files hold seconds as text)."""
    j = int(np.searchsorted(stamps[order], stamp_ns))
    near = [order[i] for i in (j - 1, j) if 0 <= i < len(order)]
    k = min(near, key=lambda i: abs(int(stamps[i]) - stamp_ns), default=None)
    return None if k is None or abs(int(stamps[k]) - stamp_ns) > 1_000_000 else int(k)


def _open_arrays(stems, counts, enc: Encoder):
    """Memory-mapped .npy files for the frames, under temporary names until complete."""
    shape = (3, enc.n_rings, enc.cols)
    out = []
    for stem, count in zip(stems, counts, strict=True):
        tmp = _tmp(encoded_files(stem)[0])
        out.append(np.lib.format.open_memmap(tmp, "w+", np.float32, (count, *shape)))
    return out


def _tmp(p: Path) -> Path:
    return p.with_name(f".{p.name}.partial.npy")


def _finish(stem: Path, motion: np.ndarray, meta: dict) -> None:
    """Move the frames into place, then the motions, then the .json that marks it complete."""
    images, motion_path, meta_path = encoded_files(stem)
    os.replace(_tmp(images), images)
    np.save(motion_path, motion)
    with atomic_write(meta_path) as f:
        json.dump(meta, f)


# Training --------------------------------------------------------------------------------------


def _network_section(base: Path) -> dict:
    from cnnslam.nn.checkpoint import load_checkpoint

    n = load_checkpoint(base).net_config
    keys = ("n_previous", "channels", "extra_convs", "mid_convs", "hidden", "fc_rank")
    return {"kind": "t", **{k: n[k] for k in keys}, "dropout": 0.0, "batch_norm": n["batch_norm"]}


def _common(drives, base: Path, n_rings: int, threads: int, lr: float, epochs) -> dict:
    s = _base_settings(base)
    return {
        "network": _network_section(base),
        "encoding": {
            "n_rings": n_rings,
            "resolution_deg": s.resolution_deg,
            "height_norm_m": s.height_norm_m,
            "min_depth_m": s.min_depth_m,
        },
        "data": {
            "root": "/",
            "train": [str(d.part("train")) for d in drives],
            "val": [str(d.part("val")) for d in drives],
            # The shipped CNN-t's augmentations (cnnslam/weights/MODELS.md): the user's few
            # drives must not teach the network their places' speeds.
            "augment_yaw_deg": 5.0,
            "augment_mirror_prob": 0.5,
            "augment_intensity_gain": 1.5,
            "augment_intensity_drop_prob": 0.1,
            "augment_world_scale": 1.15,
        },
        "optim": {
            "epochs": epochs or 10_000,  # the time budget ends the run
            "batch_size": 16,
            "lr": lr,
            "loss": "mse",
            "mse_warmup_epochs": 0,
            "max_steps_per_epoch": STEPS_PER_EPOCH,
            "max_val_samples": None,
            "bn_batches": 20,
            "ema_decay": EMA_DECAY,
            "select": "val_t_err_m",
            "distance_weight_m": 0.2,
        },
        "output": {"resume": True, "progress": False},
        "threads": threads,
        "device": "cpu",
    }


def _run_dir(work: Path, name: str, config: dict) -> Path:
    """A training folder per config (the budget left out, so that a larger one continues)."""
    key = {k: v for k, v in config.items() if k != "optim"}
    key["optim"] = {k: v for k, v in config["optim"].items() if k not in ("max_minutes", "epochs")}
    return work / f"{name}-{_key(key)}"


def _train(config: dict, run: Path, minutes: float) -> Path:
    from cnnslam.training.trainer import train

    left = minutes - _spent_minutes(run)
    if left <= 0.05 and (run / "last.pt").is_file():
        log.info("%s: the time budget is spent, keeping its last epoch", run.name)
        return run
    config["optim"]["max_minutes"] = max(left, 0.05)
    config["output"]["dir"] = str(run)

    def each(epoch: int, row: dict) -> None:
        log.info(
            "%s epoch %d: %.1f of %.1f min, validation error %.3f m (moving average %.3f m)",
            run.name.split("-")[0], epoch + 1, _spent_minutes(run), minutes,
            row.get("val_t_err_m", math.nan), row.get("ema_val_t_err_m", math.nan),
        )  # fmt: skip

    train(config, callback=each)
    return run


def _spent_minutes(run: Path) -> float:
    """Training minutes already in a run folder (its epochs' seconds)."""
    last = run / "last.pt"
    if not last.is_file():
        return 0.0
    from cnnslam.nn.checkpoint import load_checkpoint

    history = load_checkpoint(last).meta.get("history", [])
    return sum(float(h.get("seconds", 0.0)) for h in history) / 60.0


def _train_t(drives, work, base: Path, same: bool, minutes, threads, lr, epochs) -> Path:
    config = _common(drives, base, drives[0].n_rings, threads, lr, epochs)
    # The same beam count: the whole shipped network goes on learning; another: its
    # convolutions (Sec. III-B's CNN part) start a new fully connected head.
    config["init_from" if same else "init_cnn_from"] = str(base)
    config["data"]["strides"] = STRIDES
    if not same:
        config["optim"]["lr"] = 3 * lr  # a fresh head learns from scratch
    return _train(config, _run_dir(work, "cnn_t", config), minutes)


def _train_refiner(drives, work, base_refiner, first: Path, minutes, threads, lr, epochs) -> Path:
    from cnnslam.nn.checkpoint import load_checkpoint

    trained = (load_checkpoint(base_refiner).meta.get("train_config") or {}).get("data") or {}
    config = _common(drives, base_refiner, drives[0].n_rings, threads, lr, epochs)
    config["init_from"] = str(base_refiner)
    # Its own warps (datasets.Refine), on the errors of the adapted first pass.
    config["data"].update(
        refine_sigma_m=trained.get("refine_sigma_m", [0.03, 0.015, 0.015]),
        refine_rel=trained.get("refine_rel", 0.02),
        refine_warp=trained.get("refine_warp", "elevation"),
        refine_first_pass=str(first),
        augment_world_scale=1.0,
    )
    config["optim"]["distance_weight_m"] = 0.0
    run = _run_dir(work, "refiner", config)
    return _train(config, run, max(minutes, 0.05))


# Evaluation and the checkpoint -----------------------------------------------------------------


def _chosen(run: Path, drives) -> tuple[Path, dict]:
    """The network of a run with the lowest validation error (the trainer's epoch scores, the
    mean translation error on the validation parts): the best epoch of the raw weights or of
    their moving average. The held-out frames play no part. Returns its file and a record."""
    from cnnslam.nn.checkpoint import load_checkpoint

    history = load_checkpoint(run / "last.pt").meta["history"]
    raw = min(history, key=lambda h: h["score"])
    options = [(raw["score"], raw["epoch"], "raw weights", run / "best.pt")]
    if (run / "ema_best.pt").is_file():
        ema = min(history, key=lambda h: h.get("ema_score", math.inf))
        options.append((ema["ema_score"], ema["epoch"], "moving average", run / "ema_best.pt"))
    err, epoch, weights, path = min(options, key=lambda o: o[0])
    return path, {
        "epoch": int(epoch),
        "epochs": len(history),
        "weights": weights,
        "val_t_err_m": round(float(err), 5),
        "frames": sum(d.val for d in drives),
    }


def _held_out_errors(drives, model_path: Path | None) -> dict:
    """Per-frame error of a CNN-t's streamed translations on the held-out frames against the
    labels: the median relative error over the moving steps, and the mean in metres. Without a
    model (no CNN-t for this beam count), the constant-velocity prediction the mapper uses."""
    from cnnslam.lidar.encoded_set import read_encoded
    from cnnslam.nn.models import TranslationModel
    from cnnslam.training.datasets import Sequence, first_pass_errors

    model = None if model_path is None else TranslationModel.load(model_path)
    errs, truth = [], []
    for d in drives:
        images, motion, _ = read_encoded(d.part("held"))
        t = motion[:, :3, 3]
        if model is not None:
            e = first_pass_errors(model, Sequence(d.path.stem, images, motion))
        else:
            e = np.zeros_like(t)
            e[2:] = t[1:-1] - t[2:]  # the previous step repeated
        errs.append(e[2:])  # the first steps are the stream's warm-up
        truth.append(t[2:])
    e, t = np.concatenate(errs), np.concatenate(truth)
    norm = np.linalg.norm(t, axis=1)
    moving = norm > MOVING_STEP_M
    rel = np.linalg.norm(e[moving], axis=1) / norm[moving]
    return {
        "model": "constant velocity" if model_path is None else Path(model_path).name,
        "median_pct": float(100 * np.median(rel)) if len(rel) else float("nan"),
        "mean_m": float(np.linalg.norm(e, axis=1).mean()),
        "scored": int(moving.sum()),
    }


def _write_model(src: Path, dst: Path, record: dict) -> None:
    """The trained network of src as a plain checkpoint at dst, with the adaptation record
    (no optimiser state, no training history)."""
    from cnnslam.nn.checkpoint import build_network, load_checkpoint, load_weights, save_checkpoint

    ckpt = load_checkpoint(src)
    net = build_network(ckpt.net_config)
    load_weights(net, ckpt.state_dict, str(src))
    meta = {"adapted": record, "train_config": ckpt.meta.get("train_config")}
    save_checkpoint(dst, net, ckpt.encoder, meta)


def adapted_record(meta: dict) -> dict | None:
    """The adaptation record of a checkpoint's metadata (None for a simulator-trained one)."""
    rec = meta.get("adapted")
    return rec if isinstance(rec, dict) else None
