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

from cnnslam.nn.parts import CnnPart, NetConfig, ResidualConv

LOG_VAR_RANGE = (-14.0, 6.0)  # clamp of the predicted log-variance, in scaled units
# The outputs of each kind within a motion target [t_xyz | rotation vector].
OUTPUTS = {"t": slice(0, 3), "R": slice(3, 6), "Rt": slice(0, 6)}


class OdometryNet(nn.Module):
    """[B, N+1, 3, rings, cols] frames, oldest first and current last -> (mean, log_var)."""

    def __init__(self, config: NetConfig) -> None:
        super().__init__()
        config.validate()
        self.config = config
        self.cnn = CnnPart(
            config.channels,
            config.batch_norm,
            config.extra_convs,
            config.mid_convs,
            config.linear_depth_m,
            config.linear_depth_xy,
            config.column_stride,
            config.filled_mask,
        )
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

    def with_previous(self, n_previous: int) -> OdometryNet:
        """A copy that takes n_previous >= N pairs and, until trained, gives this network's
        outputs: the first fully connected layer's columns for the new pairs k = N+1.. (the
        features are concatenated k = 1..N, so they come last) start at zero."""
        n_old = self.config.n_previous
        if n_previous < n_old:
            raise ValueError(f"the network takes N = {n_old} pairs; it can grow, not shrink")
        out = OdometryNet(NetConfig(**{**self.config.to_dict(), "n_previous": int(n_previous)}))
        state = self.state_dict()
        w = state["head.2.weight"]
        pad = w.new_zeros(w.shape[0], w.shape[1] // n_old * (n_previous - n_old))
        state["head.2.weight"] = torch.cat([w, pad], dim=1)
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

    def widened(self, channels: list[int], noise: float = 0.01, seed: int = 0) -> OdometryNet:
        """A copy whose convolutions but the last have the widths `channels` (each >= this
        network's; the last, the paper's 45 x 8 x 64 output, kept), giving this network's
        outputs: each new channel copies an old one (Net2WiderNet), and the weights reading a
        channel and its copies share the old weight between them, plus noise of relative size
        `noise` that sums to zero over them, so the copies learn apart from the first step."""
        old, new = list(self.config.channels), [int(w) for w in channels]
        if (
            len(new) != len(old)
            or new[-1] != old[-1]
            or any(n < o for n, o in zip(new, old, strict=True))
        ):
            raise ValueError(
                f"widths {new} for a network of widths {old}: as many, none narrower, and the"
                f" last ({old[-1]}) kept"
            )
        if new == old:
            raise ValueError(f"the network has the widths {old} already")
        gen = torch.Generator().manual_seed(int(seed))
        # Per width, the old channel each new one copies (old ones first, as they were).
        srcs = [
            torch.cat(
                [torch.arange(o), torch.randperm(o, generator=gen).repeat(n // o + 1)[: n - o]]
            )
            for o, n in zip(old, new, strict=True)
        ]

        def reading(w: torch.Tensor, src: torch.Tensor) -> torch.Tensor:
            """Weights [out, in, ...] of a widened input: each old input's weight split over
            its copies, with noise summing to zero over them."""
            count = torch.bincount(src, minlength=w.shape[1]).to(w.dtype)
            per_in = (1, -1) + (1,) * (w.dim() - 2)
            shared = w[:, src] / count[src].view(per_in)
            eps = torch.randn(shared.shape, generator=gen, dtype=w.dtype) * noise * shared.abs()
            mean = torch.zeros_like(w).index_add_(1, src, eps) / count.view(per_in)
            return shared + eps - mean[:, src]

        state = {k: v.detach().clone() for k, v in self.state_dict().items()}
        c1 = old[0]
        for key in ("cnn.first.weight", "cnn.mask_kernel"):  # [W_a | W_b] rows
            if key in state:
                w = state[key]
                state[key] = torch.cat([w[:c1][srcs[0]], w[c1:][srcs[0]]])
        for key in ("cnn.first_bias", "cnn.depth_kernel"):
            if key in state:
                state[key] = state[key][srcs[0]]
        width = 0  # the width of the features flowing through `rest`, as an index of srcs
        for i, mod in enumerate(self.cnn.rest):
            p = f"cnn.rest.{i}."
            names = [k for k in state if k.startswith(p)]
            if isinstance(mod, nn.Conv2d):  # reads one width, writes the next
                state[p + "weight"] = reading(state[p + "weight"], srcs[width])
                width += 1
            elif isinstance(mod, ResidualConv):
                state[p + "conv.weight"] = reading(state[p + "conv.weight"], srcs[width])
            for k in names:  # every output channel, BatchNorm statistics and all
                if state[k].dim() > 0:
                    state[k] = state[k][srcs[width]]
        out = OdometryNet(NetConfig(**{**self.config.to_dict(), "channels": new}))
        out.load_state_dict(state)
        return out

    def with_linear_depth(self, cap_m: float, xy: bool = False) -> OdometryNet:
        """A copy whose first layer also reads the depth itself (NetConfig.linear_depth_m; xy:
        as x and y along the cell's bearing), its kernel for the new channels zero, so it
        gives this network's outputs until trained on."""
        if (cap := self.config.linear_depth_m) > 0:
            raise ValueError(f"the network reads the depth already (cap {cap} m)")
        if cap_m <= 0:
            raise ValueError(f"the depth cap must be > 0 m, found {cap_m}")
        grown = {"linear_depth_m": float(cap_m), "linear_depth_xy": bool(xy)}
        out = OdometryNet(NetConfig(**{**self.config.to_dict(), **grown}))
        state = {**out.state_dict(), **self.state_dict()}  # the new kernel as built: zero
        out.load_state_dict(state)
        return out

    def with_column_stride(self, stride: int) -> OdometryNet:
        """A copy for frames of `stride` times as many columns (R / stride degrees), its first
        layer of width 3 stride and that stride (NetConfig.column_stride). Each coarse kernel
        column is spread over the `stride` fine columns it covers, divided by stride, so the
        copy gives this network's outputs on the fine frames' means over each `stride`
        columns: on the coarse frames, but for how the cells' means round."""
        c = self.config
        if c.column_stride != 1:
            raise ValueError(f"the network has a column stride already ({c.column_stride})")
        if stride < 2:
            raise ValueError(f"the column stride must be >= 2, found {stride}")
        grown = {"cols": c.cols * int(stride), "column_stride": int(stride)}
        out = OdometryNet(NetConfig(**{**c.to_dict(), **grown}))
        state = self.state_dict()
        w = state["cnn.first.weight"]
        state["cnn.first.weight"] = w.repeat_interleave(int(stride), dim=3) / stride
        out.load_state_dict(state)
        return out

    def with_filled_mask(self) -> OdometryNet:
        """A copy whose first layer also reads each frame's mask of cells with points
        (NetConfig.filled_mask), its kernel zero, so it gives this network's outputs until
        trained on."""
        if self.config.filled_mask:
            raise ValueError("the network reads the filled mask already")
        out = OdometryNet(NetConfig(**{**self.config.to_dict(), "filled_mask": True}))
        out.load_state_dict({**out.state_dict(), **self.state_dict()})  # the new kernel: zero
        return out

    def output_scale(self) -> torch.Tensor:
        """Multipliers from physical units (m, rad) to the scaled outputs."""
        c = self.config
        both = [c.translation_scale] * 3 + [c.rotation_scale] * 3
        return torch.tensor(both[OUTPUTS[c.kind]])
