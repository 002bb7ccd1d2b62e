# SPDX-License-Identifier: MIT
"""The interactive viewer of a mapping run (Open3D, imported lazily so the core never needs it);
the top view PNG is drawn by cnnslam.topview."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from cnnslam.errors import DisplayError, InputError
from cnnslam.topview import TOP_VIEW_FILE

MAP_FILE = "map.ply"
POSES_FILE = "poses_kitti.txt"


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
