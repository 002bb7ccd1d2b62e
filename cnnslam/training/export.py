# SPDX-License-Identifier: MIT
"""export_checkpoint: a training checkpoint stripped to what inference needs, for shipping or for
the next recipe step, optionally grown or made smaller on the way (tools/export_model.py).

Every change but float16 keeps the network's function: the factored layer at the rank given is
the best approximation of the full one (and the change is reported), the added residual
convolutions start as the identity.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import torch

from cnnslam.errors import CheckpointError
from cnnslam.nn.checkpoint import load_network, save_checkpoint
from cnnslam.nn.regression import OdometryNet


@dataclass(frozen=True)
class Export:
    """What export_checkpoint wrote, and how far each change moved the outputs on a random
    input (None where that change was not asked for)."""

    path: Path
    net_config: dict
    rank_change: float | None  # largest change of a scaled output by the factoring
    half_change: float | None  # the same by the float16 rounding


def _probe(net: torch.nn.Module) -> tuple[torch.Tensor, ...]:
    """One random input: N+1 frames, or a classifier's M_{n-1} and 4 candidates."""
    c = net.config
    gen = torch.Generator().manual_seed(0)
    if isinstance(net, OdometryNet):
        return (torch.rand(2, c.n_previous + 1, 3, c.n_rings, c.cols, generator=gen) * 3,)
    return (
        torch.rand(2, 3, c.n_rings, c.cols, generator=gen) * 3,
        torch.rand(2, 4, 3, c.n_rings, c.cols, generator=gen) * 3,
    )


def _outputs(net: torch.nn.Module, probe) -> torch.Tensor:
    with torch.no_grad():
        out = net.eval()(*probe)
    return out[0] if isinstance(out, tuple) else out  # regression: the mean


def export_checkpoint(
    src: str | Path,
    dst: str | Path,
    recipe: str | None = None,
    half: bool = False,
    fc_rank: int = 0,
    extra_convs: int = 0,
    mid_convs: int = 0,
) -> Export:
    """Write src's network without its optimizer state to dst: deepened to extra_convs residual
    convolutions after the last pooling and/or mid_convs before the last convolution, its first
    fully connected layer factored to rank fc_rank, its weights rounded to float16 (half), in
    that order (0: unchanged). recipe is recorded in the metadata. CheckpointError for a change
    the network cannot take."""
    net, ckpt = load_network(src)
    meta = dict(ckpt.meta, exported_from=str(src))
    if recipe:
        meta["recipe"] = recipe
    meta.pop("weights_dtype", None)  # a float16 file is loaded as float32
    if (fc_rank or extra_convs or mid_convs) and not isinstance(net, OdometryNet):
        raise CheckpointError(
            f"{src}: fc_rank, extra_convs and mid_convs are for regression networks"
        )
    try:
        if extra_convs or mid_convs:
            net = net.deepened(extra_convs or None, mid_convs or None)
        probe = _probe(net)
        rank_change = half_change = None
        if fc_rank:
            small = net.factored(fc_rank)
            rank_change = float((_outputs(small, probe) - _outputs(net, probe)).abs().max())
            net = small
    except ValueError as e:
        raise CheckpointError(f"{src}: {e}") from None
    if half:
        meta["weights_dtype"] = "float16"
        ref = _outputs(net, probe)
        net.half().float()  # the weights rounded to float16, as a loader will see them
        half_change = float((_outputs(net, probe) - ref).abs().max())
        net.half()
    save_checkpoint(dst, net, dict(ckpt.encoder), meta)
    return Export(Path(dst), net.config.to_dict(), rank_change, half_change)
