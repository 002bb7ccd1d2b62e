# SPDX-License-Identifier: MIT
"""The shared "CNN part" of the odometry networks (paper Sec. III-B, Fig. 3).

A pair of encoded frames (M_n, M_{n-k}) goes through small 3x3 convolutions, each followed by ReLU
and 2x2 max pooling. With the default widths a 64 x 360 input ends as the paper's 45 x 8 x 64
feature block, read as width 45 (360 / 8) x height 8 (64 / 8) x 64 channels: in torch order
[64, 8, 45].

The first convolution sees the 6 stacked channels of the pair and is linear in each frame, so we
split its kernel into W_a (current frame) and W_b (older frame): conv([M_n, M_{n-k}]) =
conv(M_n, W_a) + conv(M_{n-k}, W_b). Each frame's two half-responses are computed once and reused
by every pair it takes part in, the speed trick that makes N previous frames cheap in streaming.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import torch
from torch import nn

N_IN = 3  # channels of one encoded frame


@dataclass
class NetConfig:
    """Everything that fixes a network's architecture (stored in checkpoints)."""

    kind: str = "t"  # "t" (CNN-t), "R" (CNN-R) or "Rt" (CNN-Rt)
    n_previous: int = 1  # N: pairs (M_n, M_{n-k}), k = 1..N
    n_rings: int = 64
    cols: int = 360
    channels: list[int] = field(default_factory=lambda: [16, 32, 64])
    # Residual 3x3 convolutions after the last pooling, at the last width: more depth where the
    # features are coarse, the paper's 45 x 8 x 64 output unchanged (ResidualConv).
    extra_convs: int = 0
    # The same before the last convolution, after the pooling before it (16 x 90 at the middle
    # width for a 64 x 360 input): depth where the features still hold a column per 4 degrees.
    mid_convs: int = 0
    hidden: int = 128  # fully connected layer after the concatenated pair features
    # > 0: that layer's weight as a product of rank fc_rank (two linear maps). It holds nearly
    # all the weights (N * 23040 inputs); rank 48 keeps the model at a few MB (regression.py).
    fc_rank: int = 0
    dropout: float = 0.2
    batch_norm: bool = False  # BatchNorm before each ReLU: several times faster to train
    # Outputs are learned in scaled units (m for translation, degrees for rotation) so that the
    # targets are of order 1; predictions are divided back.
    translation_scale: float = 1.0
    rotation_scale: float = 57.29577951308232

    @property
    def n_outputs(self) -> int:
        return {"t": 3, "R": 3, "Rt": 6}[self.kind]

    def feature_shape(self) -> tuple[int, int, int]:
        """[C, H, W] of one pair's features after the CNN part."""
        h, w = self.n_rings, self.cols
        for _ in self.channels:
            h, w = h // 2, w // 2
        return (self.channels[-1], h, w)

    def to_dict(self) -> dict:
        return asdict(self)

    def validate(self) -> None:
        if self.kind not in ("t", "R", "Rt"):
            raise ValueError(f"network kind must be t, R or Rt, found {self.kind!r}")
        if self.n_previous < 1:
            raise ValueError(f"n_previous must be >= 1, found {self.n_previous}")
        for name in ("extra_convs", "mid_convs"):
            if getattr(self, name) < 0:
                raise ValueError(f"{name} must be >= 0, found {getattr(self, name)}")
        if self.mid_convs and len(self.channels) < 2:
            raise ValueError(f"mid_convs need two or more convolutions, found {self.channels}")
        if not 0 <= self.fc_rank <= self.hidden:
            raise ValueError(
                f"fc_rank must be 0 (full) or 1..hidden={self.hidden}, found {self.fc_rank}"
            )
        c, h, w = self.feature_shape()
        if h < 1 or w < 1:
            raise ValueError(f"input {self.n_rings}x{self.cols} too small for {self.channels}")


class ResidualConv(nn.Module):
    """x -> relu(x + bn(conv(x))), no pooling (bn: BatchNorm, or nothing without it). Starts as
    the identity on the non-negative features it follows (the BatchNorm scale, or without one the
    kernel, at zero), so a network deepened with it (OdometryNet.deepened) keeps its outputs
    until trained on."""

    def __init__(self, c: int, batch_norm: bool = False) -> None:
        super().__init__()
        self.conv = nn.Conv2d(c, c, 3, padding=1, bias=not batch_norm)
        self.norm = nn.BatchNorm2d(c) if batch_norm else nn.Identity()
        for w in [self.norm.weight] if batch_norm else [self.conv.weight, self.conv.bias]:
            nn.init.zeros_(w)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return torch.relu(x + self.norm(self.conv(x)))


class CnnPart(nn.Module):
    """Pair features of the paper's shared CNN part, with the first layer split per frame."""

    def __init__(
        self,
        channels: list[int],
        batch_norm: bool = False,
        extra_convs: int = 0,
        mid_convs: int = 0,
    ) -> None:
        super().__init__()
        c1 = channels[0]
        self.c1 = c1
        # One convolution gives both halves [W_a | W_b] of the pair's first layer for a frame.
        self.first = nn.Conv2d(N_IN, 2 * c1, 3, padding=1, bias=False)
        self.first_bias = nn.Parameter(torch.zeros(c1))

        def norm(c: int) -> list[nn.Module]:
            # Applied to the summed pair response, so the per-frame split stays exact.
            return [nn.BatchNorm2d(c)] if batch_norm else []

        layers: list[nn.Module] = [*norm(c1), nn.ReLU(), nn.MaxPool2d(2)]
        self.mid_start = len(layers)
        for i, (cin, cout) in enumerate(zip(channels[:-1], channels[1:], strict=True)):
            if i == len(channels) - 2:
                self.mid_start = len(layers)  # index in `rest` of the first mid block
                layers += [ResidualConv(cin, batch_norm) for _ in range(mid_convs)]
            layers += [nn.Conv2d(cin, cout, 3, padding=1), *norm(cout), nn.ReLU(), nn.MaxPool2d(2)]
        layers += [ResidualConv(channels[-1], batch_norm) for _ in range(extra_convs)]
        self.rest = nn.Sequential(*layers)

    def frame_features(self, x: torch.Tensor) -> torch.Tensor:
        """[B, 3, H, W] frames -> [B, 2*c1, H, W]: responses to W_a (current) then W_b (older)."""
        return self.first(x)

    def pair_input(self, cur: torch.Tensor, old: torch.Tensor) -> torch.Tensor:
        """Raw frames M_n, M_{n-k} ([B, 3, H, W] each) -> pair features, the first layer as
        one 6-channel convolution. The same function as pairs(frame_features(.)), cheaper to
        train: slicing the shared responses costs more in the backward pass than it saves."""
        w = self.first.weight
        w_pair = torch.cat([w[: self.c1], w[self.c1 :]], dim=1)  # [c1, 6, 3, 3] = [W_a | W_b]
        x = torch.cat([cur, old], dim=1)
        pre = nn.functional.conv2d(x, w_pair, self.first_bias, padding=1)
        return self.rest(pre.contiguous(memory_format=torch.channels_last))

    def pairs(self, cur: torch.Tensor, old: torch.Tensor) -> torch.Tensor:
        """Frame features of M_n and M_{n-k} ([B, 2*c1, H, W] each) -> pair features."""
        pre = cur[:, : self.c1] + old[:, self.c1 :] + self.first_bias[:, None, None]
        # Channels-last: CPU max pooling runs about twice as fast (measured, tools/bench_forward).
        return self.rest(pre.contiguous(memory_format=torch.channels_last))


def gaussian_nll(
    mean: torch.Tensor,
    log_var: torch.Tensor,
    target: torch.Tensor,
    weight: torch.Tensor | None = None,
) -> torch.Tensor:
    """Mean negative log-likelihood of the targets under N(mean, exp(log_var)), per output;
    weight (broadcast against the outputs) scales each term."""
    nll = 0.5 * (log_var + (target - mean) ** 2 * torch.exp(-log_var))
    return (nll if weight is None else nll * weight).mean()
