# SPDX-License-Identifier: MIT
"""Rotation by classification (paper Sec. III-C, Figs. 6-7, Eqs. 14-15).

For each axis its own network: the current frame is rotated by every candidate angle a_i (the
classes), a comparator Gamma with shared weights scores each candidate against M_{n-1}, and a
softmax over the scores gives a probability per class. The paper's defaults are 13 classes of
0.2 deg over +-1.3 deg about the horizontal axes and 56 classes over +-5.6 deg about the vertical
one, on 0.2 deg matrices (1800 columns).

Gamma uses wider kernels with a horizontal stride (Fig. 7): rotations move the content sideways
across many columns of the fine matrix. Its first layer is split per frame, like the CNN part
(parts.py), so M_{n-1} is convolved once for all candidates. It is the slow path: 56 candidates
of 64 x 1800 take ~1.5 s per axis on 2 CPU threads (yaw candidates ~0.3 s, pitch/roll candidates
~1 s of re-encoding), against a few ms for the regression networks.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np
import torch
from torch import nn

from cnnslam.nn.parts import N_IN

# Paper Sec. III-C: (half range in degrees, number of classes) per axis.
PAPER_CLASSES = {"x": (1.3, 13), "y": (1.3, 13), "z": (5.6, 56)}
AXIS_NAMES = {"x": "roll", "y": "pitch", "z": "yaw"}


@dataclass
class ClassifierConfig:
    """Architecture of one axis classifier (stored in checkpoints)."""

    axis: str = "z"  # rotation about x (roll), y (pitch) or z (yaw) of the sensor frame
    max_deg: float = 5.6  # classes cover [-max_deg, +max_deg]
    n_classes: int = 56
    n_rings: int = 64
    cols: int = 1800
    channels: list[int] = field(default_factory=lambda: [16, 32, 64])
    # Features pooled per azimuth sector before scoring: 1 is one global mean. Forward motion
    # shifts the sides' columns the opposite ways (parallax) and the front and back hardly, so
    # the score must know where a feature lies to weigh it.
    sectors: int = 1
    kind: str = "classifier"

    def angles_rad(self) -> np.ndarray:
        """Class centres a_i: n equal bins over [-max, max]."""
        step = 2.0 * self.max_deg / self.n_classes
        return np.radians((np.arange(self.n_classes) - (self.n_classes - 1) / 2) * step)

    def to_dict(self) -> dict:
        return asdict(self)

    def validate(self) -> None:
        bad = self.n_classes < 2 or self.max_deg <= 0 or self.sectors < 1
        if self.axis not in ("x", "y", "z") or bad:
            raise ValueError(f"bad classifier config: {self.to_dict()}")


class Comparator(nn.Module):
    """Gamma: score of candidate frames [B, K, 3, H, W] against M_{n-1} [B, 3, H, W] -> [B, K]."""

    def __init__(self, config: ClassifierConfig) -> None:
        super().__init__()
        config.validate()
        self.config = config
        c = config.channels
        self.c1 = c[0]
        # Wide kernel, horizontal stride 3 (Fig. 7); halves [W_cand | W_prev] as in parts.py.
        self.first = nn.Conv2d(N_IN, 2 * c[0], (3, 9), stride=(1, 3), padding=(1, 4), bias=False)
        self.first_bias = nn.Parameter(torch.zeros(c[0]))
        # Pooling before ReLU: the same values (ReLU is monotonic), ReLU on a quarter of them.
        layers: list[nn.Module] = [nn.MaxPool2d(2), nn.ReLU()]
        for cin, cout in zip(c[:-1], c[1:], strict=True):
            layers += [nn.Conv2d(cin, cout, (3, 5), stride=(1, 2), padding=(1, 2))]
            layers += [nn.MaxPool2d(2), nn.ReLU()]
        pool = nn.AdaptiveAvgPool2d((1, config.sectors))
        self.rest = nn.Sequential(*layers, pool, nn.Flatten())
        self.score = nn.Sequential(
            nn.Linear(c[-1] * config.sectors, 64), nn.ReLU(), nn.Linear(64, 1)
        )

    def forward(self, prev: torch.Tensor, cands: torch.Tensor) -> torch.Tensor:
        b, k = cands.shape[:2]
        w, c1 = self.first.weight, self.c1
        conv = self.first._conv_forward  # each half of the kernel alone: half the work
        cl = torch.channels_last  # pooling in this layout is ~3x faster; convolutions keep it
        p = conv(prev.contiguous(memory_format=cl), w[c1:], None)  # once for all candidates
        p = p + self.first_bias[:, None, None]
        q = conv(cands.flatten(0, 1).contiguous(memory_format=cl), w[:c1], None)
        pre = q.unflatten(0, (b, k)).add_(p[:, None]).flatten(0, 1)
        return self.score(self.rest(pre)).view(b, k)


def window_estimate(p: np.ndarray, angles: np.ndarray, window: int = 3) -> tuple[float, float]:
    """Angle and sigma from class probabilities (Eqs. 14-15): weighted mean over W bins at the max.

    window = 1 is the plain arg-max. Sigma is the spread of the whole distribution about the
    estimate, plus the quantisation of one bin (step^2 / 12).
    """
    p = np.asarray(p, dtype=np.float64)
    angles = np.asarray(angles, dtype=np.float64)
    i = int(np.argmax(p))
    h = max(window, 1) // 2
    lo, hi = max(i - h, 0), min(i + h + 1, len(p))
    w = p[lo:hi]
    angle = float(np.dot(w, angles[lo:hi]) / w.sum()) if w.sum() > 0 else float(angles[i])
    step = float(angles[1] - angles[0]) if len(angles) > 1 else 0.0
    var = float(np.dot(p / p.sum(), (angles - angle) ** 2)) + step**2 / 12.0
    return angle, float(np.sqrt(var))


def class_of(angle_rad: float, config: ClassifierConfig) -> int:
    """Index of the class whose bin holds the angle (clipped to the first/last class)."""
    a = config.angles_rad()
    return int(np.argmin(np.abs(a - angle_rad)))
