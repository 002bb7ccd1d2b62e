# SPDX-License-Identifier: MIT
"""Binary little-endian PLY point clouds (x, y, z, intensity, red, green, blue) and colour maps."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cnnslam.errors import InputError
from cnnslam.io.atomic import atomic_write

PLY_TYPES = {
    "char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1",
    "short": "<i2", "int16": "<i2", "ushort": "<u2", "uint16": "<u2",
    "int": "<i4", "int32": "<i4", "uint": "<u4", "uint32": "<u4",
    "float": "<f4", "float32": "<f4", "double": "<f8", "float64": "<f8",
}  # fmt: skip

# Piecewise-linear colour maps: anchors (position 0..1, r, g, b), no matplotlib in the core.
COLORMAPS = {
    "intensity": np.array(  # dark blue -> cyan -> yellow -> white, like an inferno-ish ramp
        [[0.0, 20, 20, 80], [0.35, 30, 140, 200], [0.7, 250, 220, 60], [1.0, 255, 255, 255]]
    ),
    "height": np.array(  # jet-like: blue low, red high
        [[0.0, 40, 40, 200], [0.25, 0, 180, 255], [0.5, 60, 220, 60], [0.75, 255, 220, 0],
         [1.0, 220, 30, 30]]
    ),
}  # fmt: skip
ROBUST_PERCENTILES = (2.0, 98.0)  # colour range ignores the extreme tails


class PlyError(InputError):
    """A PLY file cannot be read as a binary point cloud."""


def write_ply(
    path: str | Path,
    xyz: np.ndarray,
    intensity: np.ndarray | None = None,
    rgb: np.ndarray | None = None,
) -> None:
    """Write points (and intensity, uint8 colours) as binary little-endian PLY, atomically."""
    xyz = np.asarray(xyz)
    n = xyz.shape[0]
    fields: list[tuple[str, str, str]] = [("x", "<f4", "float"), ("y", "<f4", "float"),
                                          ("z", "<f4", "float")]  # fmt: skip
    if intensity is not None:
        fields.append(("intensity", "<f4", "float"))
    if rgb is not None:
        fields += [("red", "u1", "uchar"), ("green", "u1", "uchar"), ("blue", "u1", "uchar")]
    data = np.empty(n, dtype=[(name, dt) for name, dt, _ in fields])
    data["x"], data["y"], data["z"] = xyz[:, 0], xyz[:, 1], xyz[:, 2]
    if intensity is not None:
        data["intensity"] = np.asarray(intensity).reshape(n)
    if rgb is not None:
        rgb = np.asarray(rgb).reshape(n, 3)
        data["red"], data["green"], data["blue"] = rgb[:, 0], rgb[:, 1], rgb[:, 2]
    header = ["ply", "format binary_little_endian 1.0", "comment cnnslam map",
              f"element vertex {n}"]  # fmt: skip
    header += [f"property {ply} {name}" for name, _, ply in fields]
    header.append("end_header")
    with atomic_write(path, "wb") as f:
        f.write(("\n".join(header) + "\n").encode("ascii"))
        f.write(data.tobytes())


def read_ply(path: str | Path) -> dict[str, np.ndarray]:
    """The vertex properties of a binary little-endian PLY file, one array per name."""
    path = Path(path)
    with open(path, "rb") as f:
        if f.readline().strip() != b"ply":
            raise PlyError(f"{path}: expected a PLY file, the first line is not 'ply'")
        elements: list[tuple[str, int, list[tuple[str, str]]]] = []
        fmt = None
        while True:
            line = f.readline()
            if not line:
                raise PlyError(f"{path}: header has no end_header")
            words = line.decode("ascii", "replace").split()
            if not words or words[0] in ("comment", "obj_info"):
                continue
            if words[0] == "end_header":
                break
            if words[0] == "format":
                fmt = words[1]
            elif words[0] == "element":
                elements.append((words[1], int(words[2]), []))
            elif words[0] == "property":
                if words[1] == "list" or words[1] not in PLY_TYPES or not elements:
                    raise PlyError(f"{path}: unsupported property line {line.strip()!r}")
                elements[-1][2].append((words[2], PLY_TYPES[words[1]]))
        if fmt != "binary_little_endian":
            raise PlyError(f"{path}: expected format binary_little_endian, found {fmt}")
        for name, count, props in elements:
            dtype = np.dtype(props)
            raw = f.read(count * dtype.itemsize)
            if len(raw) != count * dtype.itemsize:
                raise PlyError(f"{path}: truncated, element {name} wants {count} rows")
            if name == "vertex":
                data = np.frombuffer(raw, dtype=dtype)
                return {p: data[p].copy() for p, _ in props}
    raise PlyError(f"{path}: no vertex element")


def colorize(values: np.ndarray, cmap: str = "intensity") -> np.ndarray:
    """Colours (N, 3) uint8 for scalar values (intensity or height), robust to outliers."""
    if cmap not in COLORMAPS:
        raise ValueError(f"cmap must be one of {sorted(COLORMAPS)}, got {cmap!r}")
    values = np.asarray(values, dtype=np.float64).reshape(-1)
    if values.size == 0:
        return np.empty((0, 3), np.uint8)
    lo, hi = np.percentile(values, ROBUST_PERCENTILES)
    s = np.clip((values - lo) / (hi - lo), 0.0, 1.0) if hi > lo else np.zeros_like(values)
    anchors = COLORMAPS[cmap]
    rgb = np.stack([np.interp(s, anchors[:, 0], anchors[:, c]) for c in (1, 2, 3)], axis=1)
    return np.round(rgb).astype(np.uint8)
