# SPDX-License-Identifier: MIT
"""Pictures of a mapping run: the top view PNG (matplotlib) and the interactive viewer (Open3D),
both imported lazily so the core never needs them."""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from cnnslam.errors import DisplayError, InputError

if TYPE_CHECKING:
    from matplotlib.figure import Figure

MAP_FILE = "map.ply"
POSES_FILE = "poses_kitti.txt"
TOP_VIEW_FILE = "map_topview.png"
TOP_VIEW_CELLS = 1200  # cells along the longer side of the map image
HEIGHT_LABEL = "height z [m], highest point per cell (frame of the first scan)"


def height_image(map_xyz: np.ndarray) -> tuple[np.ndarray, tuple[float, float, float, float]]:
    """The map as an image of the highest point per cell, and its extent (x0, x1, y0, y1) in m:
    as clear as a scatter of every point, and milliseconds instead of seconds for millions."""
    xy = map_xyz[:, :2].astype(np.float64)
    lo_xy, hi_xy = xy.min(axis=0), xy.max(axis=0)
    cell = max(float((hi_xy - lo_xy).max()) / TOP_VIEW_CELLS, 0.05)
    ij = ((xy - lo_xy) / cell).astype(np.int64)
    shape = (int(ij[:, 1].max()) + 1, int(ij[:, 0].max()) + 1)
    flat = ij[:, 1] * shape[1] + ij[:, 0]
    top = np.full(shape[0] * shape[1], -np.inf)
    np.maximum.at(top, flat, map_xyz[:, 2].astype(np.float64))
    top = np.where(np.isfinite(top), top, np.nan).reshape(shape)
    extent = (lo_xy[0], lo_xy[0] + shape[1] * cell, lo_xy[1], lo_xy[1] + shape[0] * cell)
    return top, extent


def top_view_figure(
    poses: np.ndarray,
    map_xyz: np.ndarray | None = None,
    gt_poses: np.ndarray | None = None,
    loops: list[tuple[int, int]] | None = None,
    height: tuple[np.ndarray, tuple[float, float, float, float]] | None = None,
) -> Figure:
    """A top view (x-y) of the map coloured by height, with its colour bar, the trajectory and
    the ground truth drawn over it, and the accepted loops (pairs of scan indices) as lines
    between the two poses they join. height: the map's height image (height_image), in place
    of its points."""
    import matplotlib.patheffects as pe
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    # A bare Figure on the Agg canvas: no pyplot, so no global backend state is touched.
    fig = Figure(figsize=(9, 9), dpi=110)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    if height is None and map_xyz is not None and len(map_xyz):
        height = height_image(map_xyz)
    if height is not None:
        top, extent = height
        lo, hi = np.nanpercentile(top, [2, 98])
        image = ax.imshow(
            top, origin="lower", extent=extent, cmap="viridis", vmin=lo, vmax=hi,
            interpolation="nearest",
        )  # fmt: skip
        fig.colorbar(image, ax=ax, shrink=0.8, label=HEIGHT_LABEL)
    # The estimate solid below, the ground truth dashed above it with a white halo: where the
    # two agree the estimate shows through the dashes, and neither hides the other.
    ax.plot(poses[:, 0, 3], poses[:, 1, 3], "-", color="tab:red", lw=2.0, label="cnnslam", zorder=3)
    if gt_poses is not None:
        ax.plot(
            gt_poses[:, 0, 3], gt_poses[:, 1, 3], "--", color="black", lw=1.4, zorder=4,
            dashes=(4, 3), label="ground truth",
            path_effects=[pe.Stroke(linewidth=3.0, foreground="white"), pe.Normal()],
        )  # fmt: skip
    for n, (i, j) in enumerate(loops or ()):
        xy = poses[[i, j], :2, 3]
        ax.plot(
            xy[:, 0], xy[:, 1], "-o", color="tab:orange", lw=1.6, ms=4, zorder=6,
            label="loop closure" if n == 0 else None,
        )  # fmt: skip
    ax.plot(poses[0, 0, 3], poses[0, 1, 3], "o", color="tab:green", ms=7, label="start", zorder=5)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"map and trajectory, top view ({len(poses)} scans)")
    ax.legend(loc="best", framealpha=0.9)
    ax.grid(True, lw=0.3)
    return fig


def top_view(
    path: str | Path,
    poses: np.ndarray,
    map_xyz: np.ndarray | None = None,
    gt_poses: np.ndarray | None = None,
    loops: list[tuple[int, int]] | None = None,
    height: tuple[np.ndarray, tuple[float, float, float, float]] | None = None,
) -> None:
    """Write the top view (top_view_figure) as a PNG, atomically."""
    path = Path(path)
    fig = top_view_figure(poses, map_xyz, gt_poses, loops, height)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp.png")
    fig.savefig(tmp, bbox_inches="tight")
    os.replace(tmp, path)


class TopViewPainter:
    """top_view in a worker process (cnnslam.worker) that loads matplotlib and its fonts while
    the odometry runs, and draws while the mapper writes the rest: a third of a second of
    import and first drawing, which a short log would otherwise wait for at its end."""

    def __init__(self) -> None:
        import io

        fig = top_view_figure(
            np.tile(np.eye(4), (2, 1, 1)), height=(np.zeros((2, 2)), (0, 1, 0, 1))
        )
        fig.savefig(io.BytesIO(), format="png", bbox_inches="tight")

    def paint(self, path: str, poses: np.ndarray, height, gt_poses, loops) -> None:
        top_view(path, poses, None, gt_poses, loops, height)


def _no_display() -> str | None:
    """Why no viewer window can open here, or None when a display answers. Asked before Open3D
    is loaded: without a display Open3D falls back to offscreen rendering and its window loop
    runs, invisible, until killed."""
    wayland, x11 = os.environ.get("WAYLAND_DISPLAY"), os.environ.get("DISPLAY")
    if not wayland and not x11:
        return "no display for the viewer ($DISPLAY and $WAYLAND_DISPLAY unset)"
    if wayland:
        runtime = os.environ.get("XDG_RUNTIME_DIR", "")
        if os.path.exists(wayland if os.path.isabs(wayland) else os.path.join(runtime, wayland)):
            return None
    if x11 and _x11_answers(x11):
        return None
    shown = ", ".join(f"{k}={v}" for k, v in (("DISPLAY", x11), ("WAYLAND_DISPLAY", wayland)) if v)
    return f"no display answers at {shown}"


def _x11_answers(display: str, timeout_s: float = 1.0) -> bool:
    """Whether an X server listens at DISPLAY ([host]:N[.screen]): its local socket (a file or
    Linux's abstract name), or TCP port 6000 + N on a remote host (ssh -X)."""
    import socket

    host, _, rest = display.rpartition(":")
    number = rest.split(".")[0]
    if not number.isdigit():
        return False
    if host in ("", "unix"):
        for address in (f"/tmp/.X11-unix/X{number}", f"\0/tmp/.X11-unix/X{number}"):
            with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as sock:
                sock.settimeout(timeout_s)
                try:
                    sock.connect(address)
                    return True
                except OSError:
                    continue
        return False
    try:
        with socket.create_connection((host, 6000 + int(number)), timeout=timeout_s):
            return True
    except OSError:
        return False


def show_results(out_dir: str | Path) -> None:
    """Open the map and the trajectory of a results folder in Open3D's viewer (blocks until the
    window is closed); DisplayError naming the top view PNG when no window can be opened."""
    out_dir = Path(out_dir)
    if not out_dir.is_dir():
        found = "a file" if out_dir.exists() else "nothing"
        raise InputError(f"{out_dir}: expected a results folder of `cnnslam map`, found {found}")
    map_path = out_dir / MAP_FILE
    if not map_path.is_file():
        raise InputError(f"{map_path}: no map there (expected the map.ply `cnnslam map` writes)")
    picture = out_dir / TOP_VIEW_FILE
    instead = f"; the top view is in {picture}" if picture.is_file() else f"; no {picture} either"
    why = _no_display()
    if why is not None:
        raise DisplayError(why + instead)
    import open3d as o3d

    # Open3D's own warnings (GLFW's failure to open a window) would come on top of ours.
    o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Error)
    geometries = [o3d.io.read_point_cloud(str(map_path))]
    poses_path = out_dir / POSES_FILE
    if poses_path.is_file():
        from cnnslam.io.trajectory import read_kitti_poses

        xyz = read_kitti_poses(poses_path)[:, :3, 3]
        path = o3d.geometry.LineSet(
            points=o3d.utility.Vector3dVector(xyz),
            lines=o3d.utility.Vector2iVector(
                np.column_stack([np.arange(len(xyz) - 1)] * 2) + [0, 1]
            ),
        )
        path.paint_uniform_color([1.0, 0.0, 0.0])
        geometries.append(path)
    vis = o3d.visualization.Visualizer()
    if not vis.create_window(window_name=f"cnnslam: {out_dir}"):
        raise DisplayError(f"could not open a viewer window on this display{instead}")
    try:
        for g in geometries:
            vis.add_geometry(g)
        vis.run()
    finally:
        vis.destroy_window()
