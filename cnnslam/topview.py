# SPDX-License-Identifier: MIT
"""The top view PNG of a mapping run: the map's height image, the trajectory, the ground truth
and the loops, with axes in metres, a colour bar and a legend. Drawn with numpy and Pillow: a
plotting library costs half a second of CPU to import and draw, as much as a short log's whole
odometry."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from cnnslam.io.atomic import atomic_write

TOP_VIEW_FILE = "map_topview.png"  # in the results folder
WIDTH_PX = 1000  # the picture's width; its height follows the map's aspect
SUPERSAMPLE = 2  # lines and the map drawn at this scale and shrunk: smooth edges
MARGIN_PX = (78, 44, 150, 58)  # left, top, right (the colour bar), bottom
HEIGHT_LABEL = "height z [m], highest point per pixel (frame of the first scan)"
NO_DATA_RGB = (255, 255, 255)
GRID_RGB = (205, 205, 205)
ESTIMATE_RGB = (214, 39, 40)  # the colours matplotlib users know: tab:red, tab:orange, tab:green
LOOP_RGB = (255, 127, 14)
START_RGB = (44, 160, 44)
TRUTH_RGB = (0, 0, 0)
DASH_PX = (9.0, 6.0)  # the ground truth's dashes, on and off
# viridis at 17 even steps (from matplotlib's table), interpolated linearly: within 6/255
VIRIDIS = np.array(
    [
        [68, 1, 84], [72, 24, 106], [71, 45, 123], [66, 64, 134], [59, 82, 139], [51, 99, 141],
        [44, 114, 142], [38, 130, 142], [33, 145, 140], [31, 159, 136], [39, 173, 129],
        [61, 188, 116], [92, 200, 99], [129, 211, 77], [170, 220, 50], [213, 226, 26],
        [253, 231, 37],
    ],
    dtype=np.float64,
)  # fmt: skip


class _Frame:
    """World metres to picture pixels: equal scale on both axes, y up."""

    def __init__(self, bounds: tuple[float, float, float, float], plot_w: int, plot_h: int):
        x0, x1, y0, y1 = bounds
        pad = 0.03 * max(x1 - x0, y1 - y0, 1.0)
        x0, x1, y0, y1 = x0 - pad, x1 + pad, y0 - pad, y1 + pad
        self.scale = min(plot_w / (x1 - x0), plot_h / (y1 - y0))  # px per m
        cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
        self.w, self.h = plot_w, plot_h
        self.x0 = cx - plot_w / 2 / self.scale
        self.y1 = cy + plot_h / 2 / self.scale

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        return self.x0, self.x0 + self.w / self.scale, self.y1 - self.h / self.scale, self.y1

    def px(self, xy: np.ndarray, s: float = 1.0) -> np.ndarray:
        """Pixel coordinates (column, row) of world points in the plot, at s times its scale
        (in the whole picture: plus MARGIN_PX's left and top)."""
        return np.column_stack(
            [(xy[:, 0] - self.x0) * self.scale * s, (self.y1 - xy[:, 1]) * self.scale * s]
        )


def height_raster(map_xyz: np.ndarray, frame: _Frame, chunk: int = 1 << 20) -> np.ndarray:
    """The map as the highest point in each pixel of the plot (NaN where none): as clear as a
    scatter of every point, and milliseconds instead of seconds for millions (taken a million
    points at a time: the pixel indices of a whole city map would cost hundreds of MB)."""
    top = np.full(frame.h * frame.w, -np.inf)
    for a in range(0, len(map_xyz), chunk):
        part = map_xyz[a : a + chunk]
        px = frame.px(part[:, :2]).astype(np.int64)
        ok = (px[:, 0] >= 0) & (px[:, 0] < frame.w) & (px[:, 1] >= 0) & (px[:, 1] < frame.h)
        np.maximum.at(top, px[ok, 1] * frame.w + px[ok, 0], part[ok, 2].astype(np.float64))
    return np.where(np.isfinite(top), top, np.nan).reshape(frame.h, frame.w)


def viridis(v: np.ndarray) -> np.ndarray:
    """RGB (uint8) of values in [0, 1] (clipped; NaN as 0) on the viridis scale."""
    x = np.clip(np.nan_to_num(np.asarray(v, np.float64)), 0.0, 1.0) * (len(VIRIDIS) - 1)
    k = np.minimum(x.astype(np.int64), len(VIRIDIS) - 2)
    f = (x - k)[..., None]
    return np.round(VIRIDIS[k] * (1 - f) + VIRIDIS[k + 1] * f).astype(np.uint8)


def nice_step(span: float, ticks: int = 8) -> float:
    """A tick spacing of 1, 2 or 5 times a power of ten giving about `ticks` ticks over span."""
    raw = max(span, 1e-9) / ticks
    p = 10.0 ** math.floor(math.log10(raw))
    return next(m * p for m in (1.0, 2.0, 5.0, 10.0) if m * p >= raw * 0.999)


def _ticks(lo: float, hi: float, step: float) -> np.ndarray:
    """The multiples of step within [lo, hi]."""
    return np.arange(math.ceil(lo / step), math.floor(hi / step) + 1) * step


def _label(value: float, step: float) -> str:
    digits = max(0, -math.floor(math.log10(step)))
    return f"{0.0 if abs(value) < step / 2 else value:.{digits}f}"


def picture_frame(
    poses: np.ndarray, gt_poses: np.ndarray | None = None, map_xyz: np.ndarray | None = None
) -> _Frame:
    """The plot's scale and placement: the trajectories and the map, equal scale on both axes."""
    paths = [poses[:, :2, 3]] + ([gt_poses[:, :2, 3]] if gt_poses is not None else [])
    if map_xyz is not None and len(map_xyz):
        paths += [
            map_xyz[:, :2].min(axis=0, keepdims=True),
            map_xyz[:, :2].max(axis=0, keepdims=True),
        ]
    xy = np.concatenate(paths).astype(np.float64)
    x0, x1, y0, y1 = xy[:, 0].min(), xy[:, 0].max(), xy[:, 1].min(), xy[:, 1].max()
    plot_w = WIDTH_PX - MARGIN_PX[0] - MARGIN_PX[2]
    aspect = (y1 - y0 + 1.0) / (x1 - x0 + 1.0)
    plot_h = int(np.clip(plot_w * aspect, 0.45 * plot_w, 1.3 * plot_w))
    return _Frame((x0, x1, y0, y1), plot_w, plot_h)


def _dashes(points: np.ndarray, on: float, off: float) -> list[np.ndarray]:
    """The runs of a polyline (pixels) that its dash pattern draws."""
    seg = np.linalg.norm(np.diff(points, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    if s[-1] <= 0:
        return []
    t = np.arange(0.0, s[-1], 1.0)  # one sample a pixel along the line
    xy = np.column_stack([np.interp(t, s, points[:, 0]), np.interp(t, s, points[:, 1])])
    drawn = (t % (on + off)) < on
    edges = np.flatnonzero(np.diff(np.concatenate([[0], drawn.astype(np.int8), [0]])))
    return [xy[a:b] for a, b in zip(edges[::2], edges[1::2], strict=True) if b - a > 1]


def _line(draw, points: np.ndarray, rgb, width: float) -> None:
    if len(points) > 1:
        w = max(int(round(width)), 1)
        draw.line([tuple(p) for p in points], fill=rgb, width=w, joint="curve")


def _dot(draw, centre, radius: float, rgb, edge=(255, 255, 255)) -> None:
    x, y = centre
    draw.ellipse([x - radius, y - radius, x + radius, y + radius], fill=rgb, outline=edge)


def top_view_image(
    poses: np.ndarray,
    map_xyz: np.ndarray | None = None,
    gt_poses: np.ndarray | None = None,
    loops: list[tuple[int, int]] | None = None,
):
    """The top view (x-y) as a Pillow image: the map coloured by height with its colour bar,
    the trajectory, the ground truth dashed over it with a white edge (where the two agree the
    estimate shows between the dashes), the accepted loops (pairs of scan indices) as lines
    between the two poses they join, the start, the axes in metres and a legend."""
    from PIL import Image, ImageDraw, ImageFont

    has_map = map_xyz is not None and len(map_xyz) > 0
    frame = picture_frame(poses, gt_poses, map_xyz if has_map else None)
    left, top, _, bottom = MARGIN_PX
    plot_w, plot_h = frame.w, frame.h
    S = SUPERSAMPLE

    # The map at the picture's pixels; it and the lines drawn at S times the size and shrunk:
    # smooth lines without antialiasing
    lo = hi = None
    rgb = np.full((plot_h, plot_w, 3), NO_DATA_RGB, np.uint8)
    z = height_raster(map_xyz, frame) if has_map else None
    if z is not None and np.isfinite(z).any():
        lo, hi = np.nanpercentile(z, [2, 98])
        hi = hi if hi > lo else lo + 1.0
        lut = viridis(np.linspace(0.0, 1.0, 256))  # 256 steps of the scale
        ok = np.isfinite(z)
        rgb[ok] = lut[np.clip((z[ok] - lo) * (255.0 / (hi - lo)) + 0.5, 0, 255).astype(int)]
    rgb = rgb.repeat(S, axis=0).repeat(S, axis=1)
    canvas = Image.fromarray(rgb)
    draw = ImageDraw.Draw(canvas)
    step = nice_step(max(frame.bounds[1] - frame.bounds[0], frame.bounds[3] - frame.bounds[2]))
    bx0, bx1, by0, by1 = frame.bounds
    xticks, yticks = _ticks(bx0, bx1, step), _ticks(by0, by1, step)
    for x in xticks:
        c = (x - bx0) * frame.scale * S
        draw.line([(c, 0), (c, plot_h * S)], fill=GRID_RGB, width=1)
    for y in yticks:
        r = (by1 - y) * frame.scale * S
        draw.line([(0, r), (plot_w * S, r)], fill=GRID_RGB, width=1)
    est = frame.px(poses[:, :2, 3], S)
    _line(draw, est, ESTIMATE_RGB, 3.0 * S)
    if gt_poses is not None:
        runs = _dashes(frame.px(gt_poses[:, :2, 3], S), DASH_PX[0] * S, DASH_PX[1] * S)
        for run in runs:
            _line(draw, run, (255, 255, 255), 4.2 * S)
        for run in runs:
            _line(draw, run, TRUTH_RGB, 2.0 * S)
    for i, j in loops or ():
        ends = est[[i, j]]
        _line(draw, ends, LOOP_RGB, 1.8 * S)
        for p in ends:
            _dot(draw, p, 2.6 * S, LOOP_RGB, LOOP_RGB)
    _dot(draw, est[0], 4.5 * S, START_RGB)
    plot = canvas.resize((plot_w, plot_h), Image.Resampling.BOX)

    # The frame around it: axes, colour bar, title and legend at the picture's own scale
    W, H = WIDTH_PX, top + plot_h + bottom
    pic = Image.new("RGB", (W, H), (255, 255, 255))
    pic.paste(plot, (left, top))
    d = ImageDraw.Draw(pic)
    font = ImageFont.load_default(size=13)
    big = ImageFont.load_default(size=15)
    d.rectangle([left - 1, top - 1, left + plot_w, top + plot_h], outline=(0, 0, 0))
    for x in xticks:
        c = left + (x - bx0) * frame.scale
        d.line([(c, top + plot_h), (c, top + plot_h + 5)], fill=(0, 0, 0))
        d.text((c, top + plot_h + 7), _label(x, step), fill=(0, 0, 0), font=font, anchor="mt")
    for y in yticks:
        r = top + (by1 - y) * frame.scale
        d.line([(left - 5, r), (left, r)], fill=(0, 0, 0))
        d.text((left - 8, r), _label(y, step), fill=(0, 0, 0), font=font, anchor="rm")
    d.text((left + plot_w / 2, H - 8), "x [m]", fill=(0, 0, 0), font=font, anchor="md")
    _vertical_text(pic, "y [m]", (12, top + plot_h / 2), font)
    title = f"map and trajectory, top view ({len(poses)} scans)"
    d.text((left + plot_w / 2, top / 2), title, fill=(0, 0, 0), font=big, anchor="mm")
    if lo is not None:
        _colour_bar(pic, (left + plot_w + 22, top + plot_h * 0.1), plot_h * 0.8, lo, hi, font)
    entries = [("cnnslam", "line", ESTIMATE_RGB)]
    if gt_poses is not None:
        entries.append(("ground truth", "dashes", TRUTH_RGB))
    if loops:
        entries.append(("loop closure", "line", LOOP_RGB))
    entries.append(("start", "dot", START_RGB))
    size = _legend_size(entries, font)
    corner = _quietest_corner(est / S, size, plot_w, plot_h)
    _legend(pic, entries, size, corner, (left, top, plot_w, plot_h), font)
    return pic


def _vertical_text(pic, text: str, centre, font) -> None:
    from PIL import Image, ImageDraw

    w = int(font.getlength(text)) + 4
    label = Image.new("RGBA", (w, 18), (255, 255, 255, 0))
    ImageDraw.Draw(label).text((w / 2, 9), text, fill=(0, 0, 0, 255), font=font, anchor="mm")
    label = label.rotate(90, expand=True)
    pic.paste(label, (int(centre[0] - label.width / 2), int(centre[1] - label.height / 2)), label)


def _colour_bar(pic, corner, length: float, lo: float, hi: float, font) -> None:
    """A vertical viridis bar from lo (bottom) to hi (top) with ticks and the height label."""
    from PIL import Image, ImageDraw

    x, y = int(corner[0]), int(corner[1])
    n = int(length)
    bar = viridis(np.linspace(1.0, 0.0, n))[:, None, :].repeat(16, axis=1)
    pic.paste(Image.fromarray(np.ascontiguousarray(bar)), (x, y))
    d = ImageDraw.Draw(pic)
    d.rectangle([x - 1, y - 1, x + 16, y + n], outline=(0, 0, 0))
    step = nice_step(hi - lo, 5)
    for v in _ticks(lo, hi, step):
        r = y + (hi - v) / (hi - lo) * (n - 1)
        d.line([(x + 16, r), (x + 20, r)], fill=(0, 0, 0))
        d.text((x + 23, r), _label(v, step), fill=(0, 0, 0), font=font, anchor="lm")
    _vertical_text(pic, HEIGHT_LABEL, (x + 78, y + n / 2), font)


LEGEND_ROW_PX, LEGEND_PAD_PX, LEGEND_SAMPLE_PX = 20, 8, 30


def _legend_size(entries, font) -> tuple[int, int]:
    """Width and height of the legend box of these entries."""
    w = LEGEND_PAD_PX * 3 + LEGEND_SAMPLE_PX + int(max(font.getlength(t) for t, _, _ in entries))
    return w, LEGEND_PAD_PX * 2 + LEGEND_ROW_PX * len(entries)


def _corner_origin(corner: str, size, w: int, h: int) -> tuple[int, int]:
    """Top left of a box of size in the corner ("nw", "ne", "sw", "se") of a w x h plot."""
    return (8 if corner[1] == "w" else w - size[0] - 8, 8 if corner[0] == "n" else h - size[1] - 8)


def _quietest_corner(est_px: np.ndarray, size, w: int, h: int) -> str:
    """The plot corner where a box of size covers the fewest poses: where the legend hides
    the least of the trajectory."""

    def covered(corner: str) -> int:
        x0, y0 = _corner_origin(corner, size, w, h)
        inside = (est_px[:, 0] >= x0) & (est_px[:, 0] <= x0 + size[0])
        inside &= (est_px[:, 1] >= y0) & (est_px[:, 1] <= y0 + size[1])
        return int(inside.sum())

    return min(("nw", "ne", "sw", "se"), key=covered)


def _legend(pic, entries, size, corner: str, plot, font) -> None:
    """The legend box of size in a corner of the plot (left, top, width, height of it)."""
    from PIL import ImageDraw

    d = ImageDraw.Draw(pic)
    row, pad, sample = LEGEND_ROW_PX, LEGEND_PAD_PX, LEGEND_SAMPLE_PX
    dx, dy = _corner_origin(corner, size, plot[2], plot[3])
    x0, y0 = plot[0] + dx, plot[1] + dy
    d.rounded_rectangle(
        [x0, y0, x0 + size[0], y0 + size[1]], 4, fill=(255, 255, 255), outline=(160, 160, 160)
    )
    for k, (text, kind, rgb) in enumerate(entries):
        y = y0 + pad + row * k + row / 2
        a, b = x0 + pad, x0 + pad + sample
        if kind == "line":
            d.line([(a, y), (b, y)], fill=rgb, width=3)
        elif kind == "dashes":
            d.line([(a, y), (a + 11, y)], fill=rgb, width=2)
            d.line([(a + 18, y), (b, y)], fill=rgb, width=2)
        else:
            _dot(d, ((a + b) / 2, y), 5, rgb)
        d.text((b + pad, y), text, fill=(0, 0, 0), font=font, anchor="lm")


def top_view(
    path: str | Path,
    poses: np.ndarray,
    map_xyz: np.ndarray | None = None,
    gt_poses: np.ndarray | None = None,
    loops: list[tuple[int, int]] | None = None,
) -> None:
    """Write the top view (top_view_image) as a PNG, atomically."""
    pic = top_view_image(poses, map_xyz, gt_poses, loops)
    with atomic_write(path, "wb") as f:
        pic.save(f, format="PNG", compress_level=3)
