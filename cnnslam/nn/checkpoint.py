# SPDX-License-Identifier: MIT
"""Checkpoints: weights + the config that built the network + encoder settings + metadata.

The file is a plain dict of tensors and JSON strings, written atomically with torch.save and read
with torch.load(weights_only=True), so loading never unpickles arbitrary objects.
"""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass
from pathlib import Path

import torch
from torch import nn

from cnnslam.errors import CheckpointError
from cnnslam.io.atomic import atomic_write
from cnnslam.nn.classification import ClassifierConfig, Comparator
from cnnslam.nn.parts import NetConfig
from cnnslam.nn.regression import OdometryNet

log = logging.getLogger(__name__)

FORMAT = "cnnslam-checkpoint/1"
# Network options that older checkpoints record, at the values that made them do nothing; a
# file with any other value holds a network this code no longer builds.
RETIRED_OPTIONS = {
    "linear_depth_m": 0.0,
    "linear_depth_xy": False,
    "column_stride": 1,
    "filled_mask": False,
}


@dataclass
class Checkpoint:
    """A loaded checkpoint file."""

    state_dict: dict[str, torch.Tensor]
    net_config: dict
    encoder: dict  # EncoderSettings.to_dict()
    meta: dict  # training metadata: epoch, losses, data, seed...
    optimizer: dict | None = None


def current_net_config(net_config: dict, where: str = "checkpoint") -> dict:
    """A stored network config without the retired options it records at their no-op values;
    CheckpointError if one is set to anything else."""
    if not isinstance(net_config, dict) or net_config.get("kind") == "classifier":
        return net_config
    cfg = dict(net_config)
    for key, off in RETIRED_OPTIONS.items():
        if key in cfg and cfg.pop(key) != off:
            raise CheckpointError(
                f"{where}: its network uses {key}={net_config[key]!r}, an option this version "
                "no longer has; use the cnnslam release that trained it"
            )
    return cfg


def build_network(net_config: dict) -> nn.Module:
    """The untrained network a config describes (regression or classifier)."""
    cfg = dict(net_config)
    try:
        if cfg.get("kind") == "classifier":
            return Comparator(ClassifierConfig(**cfg))
        return OdometryNet(NetConfig(**cfg))
    except (TypeError, ValueError) as e:
        raise CheckpointError(f"network config not understood: {e}") from None


def save_checkpoint(
    path: str | Path,
    net: nn.Module,
    encoder: dict,
    meta: dict | None = None,
    optimizer: dict | None = None,
) -> None:
    """Write net (with its .config), encoder settings and metadata to path atomically."""
    net = getattr(net, "module", net)  # unwrap DistributedDataParallel
    blob = {
        "format": FORMAT,
        "state_dict": {k: v.detach().cpu() for k, v in net.state_dict().items()},
        "net_config": json.dumps(net.config.to_dict()),
        "encoder": json.dumps(encoder),
        "meta": json.dumps(meta or {}),
    }
    if optimizer is not None:
        blob["optimizer"] = optimizer
    with atomic_write(path, "wb") as f:
        torch.save(blob, f)


def load_checkpoint(path: str | Path) -> Checkpoint:
    """Read a checkpoint file; CheckpointError if it is missing, truncated or foreign."""
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"{path}: checkpoint not found")
    try:
        blob = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as e:  # torch raises many types on corrupt or truncated files
        raise CheckpointError(
            f"{path}: not a cnnslam checkpoint (expected a .pt file written by `cnnslam train`; "
            f"torch cannot read it: {type(e).__name__})"
        ) from None
    if not isinstance(blob, dict) or blob.get("format") != FORMAT:
        raise CheckpointError(f"{path}: not a cnnslam checkpoint (expected format {FORMAT})")
    try:
        net_config = json.loads(blob["net_config"])
    except (KeyError, TypeError, json.JSONDecodeError) as e:
        raise CheckpointError(f"{path}: checkpoint is missing or garbles {e}") from None
    try:
        return Checkpoint(
            state_dict=blob["state_dict"],
            net_config=current_net_config(net_config, str(path)),
            encoder=json.loads(blob["encoder"]),
            meta=json.loads(blob["meta"]),
            optimizer=blob.get("optimizer"),
        )
    except (KeyError, TypeError, json.JSONDecodeError) as e:
        raise CheckpointError(f"{path}: checkpoint is missing or garbles {e}") from None


def load_weights(net: nn.Module, state: dict[str, torch.Tensor], where: str = "checkpoint") -> None:
    """Load a state dict, turning any key or shape mismatch into a one-line CheckpointError."""
    own = net.state_dict()
    missing = sorted(set(own) - set(state))
    extra = sorted(set(state) - set(own))
    if missing or extra:
        raise CheckpointError(
            f"{where}: architecture mismatch: missing {missing[:3]}, unexpected {extra[:3]}"
        )
    for k, v in own.items():
        if tuple(state[k].shape) != tuple(v.shape):
            raise CheckpointError(
                f"{where}: architecture mismatch at {k}: checkpoint {tuple(state[k].shape)}, "
                f"network {tuple(v.shape)}"
            )
    net.load_state_dict(state)


def load_network(path: str | Path) -> tuple[nn.Module, Checkpoint]:
    """The network of a checkpoint with its weights, in eval mode."""
    ckpt = load_checkpoint(path)
    net = build_network(ckpt.net_config)
    load_weights(net, ckpt.state_dict, str(path))
    return net.eval(), ckpt


def describe(path: str | Path) -> str:
    """A few lines on a checkpoint: its network, encoder, training and `cnnslam adapt` record."""
    ckpt = load_checkpoint(path)
    n, e, meta = ckpt.net_config, ckpt.encoder, ckpt.meta
    lines = [
        f"Checkpoint: {path}",
        f"Network:    CNN-{n.get('kind')}"
        + (f", N = {n['n_previous']} previous frames" if "n_previous" in n else "")
        + f", {sum(v.numel() for v in ckpt.state_dict.values()):,} weights",
        f"Encoder:    {e.get('n_rings')} rings x {round(360 / e.get('resolution_deg', 1.0))} "
        f"cones (R = {e.get('resolution_deg')} deg), height / {e.get('height_norm_m')} m",
    ]
    rec = meta.get("adapted")
    if isinstance(rec, dict) and not rec.get("first_pass"):
        logs = rec.get("logs") or []
        lines.append(
            f"Adapted:    {rec.get('created', '?')} from {rec.get('base', '?')} on {len(logs)} "
            f"log(s), {rec.get('n_rings')} beams ({', '.join(rec.get('sensor') or [])}), "
            f"{rec.get('minutes', 0):.1f} min of training"
        )
        for x in logs:
            lines.append(
                f"            {x['name']}: {x['frames']} frames, {x['trained']} trained on, "
                f"{x['held_out']} held out"
            )
        h = rec.get("held_out") or {}
        b, a = h.get("before") or {}, h.get("after") or {}
        if b and a:
            lines.append(
                f"Held out:   {h.get('frames')} frames, per-frame CNN-t error median "
                f"{b['median_pct']:.1f} % -> {a['median_pct']:.1f} %, mean {b['mean_m']:.3f} -> "
                f"{a['mean_m']:.3f} m (before: {b['model']})"
            )
        c = rec.get("chosen") or {}
        if c:
            lines.append(
                f"Chosen:     epoch {c['epoch']} of {c['epochs']} ({c['weights']}), validation "
                f"error {c['val_t_err_m']:.3f} m on {c['frames']} frames"
            )
        if rec.get("refiner_of"):
            lines.append(f"Refiner of: {rec['refiner_of']}")
        elif "refiner" in rec:
            lines.append(f"Refiner:    {rec['refiner'] or 'none (map runs without one)'}")
    else:
        tc = meta.get("train_config") or {}
        data = tc.get("data") or {}
        lines.append(
            f"Trained:    {meta.get('epoch', '?')} epochs on {len(data.get('train') or [])} "
            f"data entries under {data.get('root', '?')} (the simulator's drives)"
        )
    return "\n".join(lines)
