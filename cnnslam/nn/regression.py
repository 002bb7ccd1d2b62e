# SPDX-License-Identifier: MIT
"""CNN-t, CNN-R and CNN-Rt: odometry regression from N pairs of frames (paper Sec. III-B, Fig. 3-5).

The pairs (M_n, M_{n-k}), k = 1..N, share the CNN part; their features are concatenated and a
fully connected head regresses the motion of frame n in frame n-1 (translation in metres and/or
rotation vector), plus a log-variance per output so that each pose-graph factor gets a
covariance (trained with the Gaussian negative log-likelihood).
"""

from __future__ import annotations

import torch
from torch import nn

from cnnslam.nn.parts import CnnPart, NetConfig

LOG_VAR_RANGE = (-14.0, 6.0)  # clamp of the predicted log-variance, in scaled units


class OdometryNet(nn.Module):
    """[B, N+1, 3, rings, cols] frames, oldest first and current last -> (mean, log_var)."""

    def __init__(self, config: NetConfig) -> None:
        super().__init__()
        config.validate()
        self.config = config
        self.cnn = CnnPart(config.channels, config.batch_norm)
        c, h, w = config.feature_shape()
        self.head = nn.Sequential(
            nn.Flatten(),
            nn.Dropout(config.dropout),
            nn.Linear(config.n_previous * c * h * w, config.hidden),
            nn.ReLU(),
            nn.Linear(config.hidden, 2 * config.n_outputs),
        )

    def forward(self, frames: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        # Batches: one 6-channel first layer per pair (cheap backward). Streaming (models.py)
        # shares each frame's first-layer responses across its pairs: forward_frame_features.
        cur, old = self._pairs(frames)
        return self._head(self.cnn.pair_input(cur, old), frames.shape[0])

    def forward_frame_features(self, feats: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """[B, N+1, 2*c1, H, W] first-layer frame features -> (mean, log_var), scaled units."""
        cur, old = self._pairs(feats)
        return self._head(self.cnn.pairs(cur, old), feats.shape[0])

    def _pairs(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """[B, N+1, ...] oldest first -> current and older halves [B*N, ...] of the N pairs;
        pair k (k = 1..N) pairs the current frame with frame n-k, index -1-k."""
        b, n1 = x.shape[:2]
        n = n1 - 1
        if n != self.config.n_previous:
            raise ValueError(f"expected {self.config.n_previous + 1} frames, got {n1}")
        cur = x[:, -1:].expand(b, n, *x.shape[2:]).flatten(0, 1)
        return cur, x[:, :-1].flip(1).flatten(0, 1)

    def _head(self, pair: torch.Tensor, b: int) -> tuple[torch.Tensor, torch.Tensor]:
        """[B*N, C, h, w] pair features, ordered k = 1..N per sample -> (mean, log_var)."""
        out = self.head(pair.unflatten(0, (b, self.config.n_previous)))
        mean, log_var = out.chunk(2, dim=1)
        return mean, log_var.clamp(*LOG_VAR_RANGE)

    def output_scale(self) -> torch.Tensor:
        """Multipliers from physical units (m, rad) to the scaled outputs."""
        c = self.config
        t, r = [c.translation_scale] * 3, [c.rotation_scale] * 3
        return torch.tensor({"t": t, "R": r, "Rt": t + r}[c.kind])
