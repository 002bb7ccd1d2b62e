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
# The outputs of each kind within a motion target [t_xyz | rotation vector].
OUTPUTS = {"t": slice(0, 3), "R": slice(3, 6), "Rt": slice(0, 6)}


class OdometryNet(nn.Module):
    """[B, N+1, 3, rings, cols] frames, oldest first and current last -> (mean, log_var)."""

    def __init__(self, config: NetConfig) -> None:
        super().__init__()
        config.validate()
        self.config = config
        self.cnn = CnnPart(config.channels, config.batch_norm, config.extra_convs, config.mid_convs)
        c, h, w = config.feature_shape()
        n_in, r = config.n_previous * c * h * w, config.fc_rank
        fc = (
            [nn.Linear(n_in, r, bias=False), nn.Linear(r, config.hidden)]
            if r
            else [nn.Linear(n_in, config.hidden)]
        )
        self.head = nn.Sequential(
            nn.Flatten(),
            nn.Dropout(config.dropout),
            *fc,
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

    def factored(self, rank: int) -> OdometryNet:
        """A copy whose first fully connected layer is its best rank-`rank` product (SVD,
        Eckart-Young), split W ~ (U sqrt(S)) (sqrt(S) V^T) so both factors train alike."""
        if self.config.fc_rank:
            raise ValueError(f"the network is already factored (fc_rank {self.config.fc_rank})")
        cfg = NetConfig(**{**self.config.to_dict(), "fc_rank": int(rank)})
        out = OdometryNet(cfg)
        state = {k: v for k, v in self.state_dict().items() if not k.startswith("head.")}
        fc, last = self.head[2], self.head[4]
        U, S, Vh = torch.linalg.svd(fc.weight.detach().double(), full_matrices=False)
        root = S[:rank].sqrt()
        state["head.2.weight"] = (root[:, None] * Vh[:rank]).to(fc.weight.dtype)
        state["head.3.weight"] = (U[:, :rank] * root).to(fc.weight.dtype)
        state["head.3.bias"] = fc.bias.detach().clone()
        state["head.5.weight"] = last.weight.detach().clone()
        state["head.5.bias"] = last.bias.detach().clone()
        out.load_state_dict(state)
        return out

    def deepened(self, extra_convs: int | None = None, mid_convs: int | None = None) -> OdometryNet:
        """A copy with more residual convolutions in the CNN part, extra_convs after its last
        pooling and/or mid_convs before its last convolution (the new ones after those it has,
        each the identity until trained), otherwise the same weights, so it gives this
        network's outputs."""
        c = self.config
        extra = c.extra_convs if extra_convs is None else int(extra_convs)
        mid = c.mid_convs if mid_convs is None else int(mid_convs)
        if extra < c.extra_convs or mid < c.mid_convs or extra + mid == c.extra_convs + c.mid_convs:
            raise ValueError(
                f"the network has {c.extra_convs} extra and {c.mid_convs} mid convolutions; "
                f"it can gain, not lose (asked for {extra} and {mid})"
            )
        out = OdometryNet(NetConfig(**{**c.to_dict(), "extra_convs": extra, "mid_convs": mid}))
        # Modules of `rest` after this network's mid blocks move down by the new ones.
        after, shift = self.cnn.mid_start + c.mid_convs, mid - c.mid_convs
        own = out.state_dict()
        for key, value in self.state_dict().items():
            parts = key.split(".")
            if parts[:2] == ["cnn", "rest"] and int(parts[2]) >= after:
                parts[2] = str(int(parts[2]) + shift)
            own[".".join(parts)] = value
        out.load_state_dict(own)
        return out

    def output_scale(self) -> torch.Tensor:
        """Multipliers from physical units (m, rad) to the scaled outputs."""
        c = self.config
        both = [c.translation_scale] * 3 + [c.rotation_scale] * 3
        return torch.tensor(both[OUTPUTS[c.kind]])
