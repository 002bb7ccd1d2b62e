# SPDX-License-Identifier: MIT
"""Procedural seeded worlds laid out along the road path, built lazily in square tiles.

Every triangle carries a material (reflectivity 0..1, chance of no return). Tiles are seeded by
their grid index, so a revisited place looks the same and the build order does not matter.
"""

from __future__ import annotations

import logging
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np
import open3d as o3d

from cnnslam.errors import SimulationError

log = logging.getLogger(__name__)

# name: (reflectivity, chance of no return), on KITTI's 0..1 intensity scale, which the HDL-64E
# calibration compresses: most surfaces read 0.25-0.45, paint and signs bright, glass and tyres
# dark; glass mostly transmits or mirrors the beam away, foliage lets some beams through.
MATERIALS: dict[str, tuple[float, float]] = {
    "asphalt": (0.28, 0.0), "marking": (0.70, 0.0), "concrete": (0.32, 0.0),
    "curb": (0.34, 0.0), "grass": (0.40, 0.0), "soil": (0.30, 0.0), "wall": (0.36, 0.0),
    "glass": (0.05, 0.6), "car_paint": (0.28, 0.0), "car_glass": (0.04, 0.5),
    "tyre": (0.05, 0.1), "metal": (0.36, 0.0), "sign": (0.95, 0.0), "foliage": (0.42, 0.25),
    "bark": (0.26, 0.0), "rail": (0.45, 0.0), "wood": (0.32, 0.0),
}  # fmt: skip
MATERIAL_ID = {name: k for k, name in enumerate(MATERIALS)}
MATERIAL_DROPOUT = np.array([d for _, d in MATERIALS.values()], dtype=np.float32)

# Road half width (m) to the curb or the shoulder edge, with the sensor driving on the centre line.
ROAD_HALF_WIDTH_M = {"urban": 6.5, "highway": 9.0, "country": 3.5, "tunnel": 4.5, "blocks": 6.5}
TUNNEL_WALL_M = 1.0  # the tunnel's walls stand this far beyond the road's edge
TUNNEL_HEIGHT_M = 6.0  # ceiling above the road
BLOCK_PERIOD_M = 40  # the blocks world repeats one street block every this many stations (m)
WORLDS = tuple(ROAD_HALF_WIDTH_M)


def check_world(kind: str) -> str:
    """The world kind, or SimulationError naming the valid values."""
    if kind not in ROAD_HALF_WIDTH_M:
        raise SimulationError(f"--world {kind!r} is unknown; valid values: {', '.join(WORLDS)}")
    return kind


@dataclass
class Mesh:
    """Triangles with a reflectivity and a material id each."""

    vertices: np.ndarray  # (V, 3) float32, world metres
    triangles: np.ndarray  # (F, 3) int32
    reflectivity: np.ndarray  # (F,) float32
    material: np.ndarray  # (F,) uint8

    @staticmethod
    def concat(meshes: list[Mesh]) -> Mesh:
        """One mesh holding all triangles of the given ones."""
        meshes = [m for m in meshes if len(m.triangles)]
        if not meshes:
            return Mesh(
                np.zeros((0, 3), np.float32),
                np.zeros((0, 3), np.int32),
                np.zeros(0, np.float32),
                np.zeros(0, np.uint8),
            )
        offs = np.cumsum([0] + [len(m.vertices) for m in meshes[:-1]])
        return Mesh(
            np.concatenate([m.vertices for m in meshes]).astype(np.float32),
            np.concatenate([m.triangles + o for m, o in zip(meshes, offs, strict=True)]).astype(
                np.int32
            ),
            np.concatenate([m.reflectivity for m in meshes]).astype(np.float32),
            np.concatenate([m.material for m in meshes]).astype(np.uint8),
        )


class _Builder:
    """Accumulates primitives in local object frames, placed in the world by (yaw, position)."""

    def __init__(self) -> None:
        self.v: list[np.ndarray] = []
        self.f: list[np.ndarray] = []
        self.r: list[np.ndarray] = []
        self.m: list[np.ndarray] = []
        self.n = 0

    def add(self, v, f, mat: str, refl: float | None = None, pose=None) -> None:
        if pose is not None:
            R, t = pose
            v = v @ R.T + t
        refl = MATERIALS[mat][0] if refl is None else refl
        self.v.append(v)
        self.f.append(f + self.n)
        self.r.append(np.full(len(f), refl, np.float32))
        self.m.append(np.full(len(f), MATERIAL_ID[mat], np.uint8))
        self.n += len(v)

    def mesh(self) -> Mesh:
        if not self.v:
            return Mesh.concat([])
        return Mesh(
            np.concatenate(self.v).astype(np.float32),
            np.concatenate(self.f).astype(np.int32),
            np.concatenate(self.r),
            np.concatenate(self.m),
        )


_BOX_F = np.array([[0, 2, 1], [0, 3, 2], [4, 5, 6], [4, 6, 7], [0, 1, 5], [0, 5, 4],
                   [1, 2, 6], [1, 6, 5], [2, 3, 7], [2, 7, 6], [3, 0, 4], [3, 4, 7]])  # fmt: skip


def box(lo, hi, top_shrink=(0.0, 0.0)):
    """Axis-aligned box (or a frustum when the top face is shrunk) -> (vertices, faces)."""
    (x0, y0, z0), (x1, y1, z1) = lo, hi
    sx, sy = top_shrink
    v = np.array(
        [
            [x0, y0, z0],
            [x1, y0, z0],
            [x1, y1, z0],
            [x0, y1, z0],
            [x0 + sx, y0 + sy, z1],
            [x1 - sx, y0 + sy, z1],
            [x1 - sx, y1 - sy, z1],
            [x0 + sx, y1 - sy, z1],
        ],
        dtype=np.float64,
    )
    return v, _BOX_F


def prism(radius: float, z0: float, z1: float, sides: int = 8):
    """Vertical n-sided prism (a pole, a trunk) centred on the z axis."""
    a = np.linspace(0, 2 * np.pi, sides, endpoint=False)
    ring = np.stack([radius * np.cos(a), radius * np.sin(a)], 1)
    v = np.concatenate([np.c_[ring, np.full(sides, z0)], np.c_[ring, np.full(sides, z1)]])
    k = np.arange(sides)
    k1 = (k + 1) % sides
    f = np.concatenate([np.stack([k, k1, k1 + sides], 1), np.stack([k, k1 + sides, k + sides], 1)])
    return v, f


_ICO = o3d.geometry.TriangleMesh.create_icosahedron(1.0).subdivide_loop(1)
_ICO_V, _ICO_F = np.asarray(_ICO.vertices), np.asarray(_ICO.triangles)


def blob(rng: np.random.Generator, radii, center):
    """An irregular foliage blob: a subdivided icosahedron with its vertices pushed in and out."""
    v = _ICO_V / np.linalg.norm(_ICO_V, axis=1, keepdims=True)
    v = v * rng.uniform(0.7, 1.25, (len(v), 1)) * np.asarray(radii) + np.asarray(center)
    return v, _ICO_F


def car_mesh(rng: np.random.Generator, b: _Builder, pose) -> None:
    """A car: body, tapered cabin with glass, four wheels; local x forward, z up from the road."""
    L, W = rng.uniform(3.9, 4.8), rng.uniform(1.7, 1.9)
    paint = float(np.clip(rng.normal(0.28, 0.12), 0.05, 0.75))
    b.add(*box((-L / 2, -W / 2, 0.3), (L / 2, W / 2, 0.95)), "car_paint", paint, pose)
    cab = L * rng.uniform(0.45, 0.6)
    b.add(
        *box(
            (-cab / 2 - 0.3, -W / 2 + 0.05, 0.95),
            (cab / 2 - 0.3, W / 2 - 0.05, 1.45),
            top_shrink=(0.35, 0.12),
        ),
        "car_glass",
        None,
        pose,
    )
    for sx in (-1, 1):
        for sy in (-1, 1):
            c = np.array([sx * (L / 2 - 0.75), sy * (W / 2 - 0.13), 0.0])
            b.add(*box(c + (-0.33, -0.13, 0), c + (0.33, 0.13, 0.62)), "tyre", None, pose)


class PathIndex:
    """Stations of the road path on a coarse grid, for near-road and revisit queries."""

    def __init__(self, stations: np.ndarray, cell_m: float = 12.0):
        self.xy = stations[:, :2]
        self.cell = cell_m
        keys = np.floor(self.xy / cell_m).astype(np.int64)
        self.grid: dict[tuple[int, int], np.ndarray] = {}
        order = np.lexsort((keys[:, 1], keys[:, 0]))
        ks = keys[order]
        cuts = np.flatnonzero(np.any(np.diff(ks, axis=0) != 0, axis=1)) + 1
        for chunk in np.split(order, cuts):
            self.grid[tuple(keys[chunk[0]])] = chunk

    def near(self, p: np.ndarray) -> np.ndarray:
        """Indices of stations in the 3x3 cells around point p (2,)."""
        kx, ky = np.floor(p / self.cell).astype(np.int64)
        parts = [self.grid.get((kx + dx, ky + dy)) for dx in (-1, 0, 1) for dy in (-1, 0, 1)]
        parts = [q for q in parts if q is not None]
        return np.concatenate(parts) if parts else np.zeros(0, np.int64)

    def min_dist(self, pts: np.ndarray) -> float:
        """Smallest distance of any of pts (N, 2) to the path (inf when farther than a cell)."""
        best = np.inf
        for p in pts:
            idx = self.near(p)
            if len(idx):
                best = min(best, float(np.min(np.linalg.norm(self.xy[idx] - p, axis=1))))
        return best


def _extend(st: np.ndarray, length_m: float) -> np.ndarray:
    """The path with straight, level run-outs at both ends, so a short drive sees a whole street."""
    n = int(length_m)
    if n <= 0 or len(st) < 2:
        return st
    steps = np.arange(1, n + 1, dtype=float)[:, None]

    def run(end, prev):
        d = end[:2] - prev[:2]
        d = d / max(np.linalg.norm(d), 1e-9)
        return np.c_[end[:2] + steps * d, np.full(n, end[2])]

    return np.concatenate([run(st[0], st[1])[::-1], st, run(st[-1], st[-2])])


class World:
    """A seeded world of one kind along a road path; static_scene() gives the tiles near a point."""

    def __init__(
        self,
        kind: str,
        stations: np.ndarray,
        seed: int = 0,
        tile_m: float = 50.0,
        ground_step_m: float = 1.25,
        corridor_m: float = 110.0,
        cache_tiles: int = 96,
        extend_m: float = 150.0,
    ):
        self.kind = check_world(kind)
        if len(stations) < 2:
            raise SimulationError("--trajectory or --seconds gives a path shorter than 2 m")
        self.st = _extend(np.asarray(stations, dtype=np.float64), extend_m)
        tg = np.gradient(self.st[:, :2], axis=0)
        self.tangent = tg / np.maximum(np.linalg.norm(tg, axis=1, keepdims=True), 1e-9)
        self.seed, self.tile_m, self.step = int(seed), tile_m, ground_step_m
        self.corridor = corridor_m
        self.w_r = ROAD_HALF_WIDTH_M[kind]
        self.index = PathIndex(self.st)
        self._cache: OrderedDict[tuple[int, int], Mesh] = OrderedDict()
        self._cache_n = cache_tiles
        self._anchor: np.ndarray | None = None
        self._scene: tuple | None = None
        trng = np.random.default_rng([self.seed, 7])
        self._noise_k = trng.normal(0, 1, (4, 2)) * (2 * np.pi / trng.uniform(80, 250, (4, 1)))
        self._noise_ph = trng.uniform(0, 2 * np.pi, 4)
        self._noise_amp = {"urban": 0.0, "highway": 2.0, "country": 3.5}.get(kind, 0.0)
        # A station is a revisit when an earlier, far-back station lies within 4 m of it; objects
        # are only seeded on the first pass, so loops meet the same buildings again.
        self.first_pass = np.ones(len(self.st), bool)
        for i in range(len(self.st)):
            idx = self.index.near(self.st[i, :2])
            idx = idx[idx < i - 40]
            if len(idx) and np.min(np.linalg.norm(self.st[idx, :2] - self.st[i, :2], axis=1)) < 4:
                self.first_pass[i] = False

    # -- terrain -------------------------------------------------------------------------------
    def _noise(self, xy: np.ndarray) -> np.ndarray:
        ang = xy @ self._noise_k.T + self._noise_ph
        return self._noise_amp * np.sin(ang).sum(1) / 2.0

    def _profile(self, d: np.ndarray) -> np.ndarray:
        """Height (m) above the road centre at lateral distance d from the path."""
        w = self.w_r
        if self.kind == "tunnel":
            return np.zeros_like(d)
        if self.kind in ("urban", "blocks"):
            return np.where(d > w, 0.15, 0.0)  # sidewalk behind a 15 cm curb
        if self.kind == "highway":
            ditch = -0.6 * np.exp(-(((d - w - 5.0) / 2.0) ** 2))
            return np.where(d > w + 2, ditch, 0.0)
        return np.where(d > w + 1.0, -0.2, 0.0)

    def ground_height(self, xy: np.ndarray, local: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(ground z, lateral distance) at points xy (N, 2) from the stations `local`."""
        z = np.empty(len(xy))
        d = np.empty(len(xy))
        for a in range(0, len(xy), 2048):
            q = xy[a : a + 2048]
            dd = np.linalg.norm(q[:, None, :] - self.st[local, None, :2].transpose(1, 0, 2), axis=2)
            j = np.argmin(dd, axis=1)
            d[a : a + 2048] = dd[np.arange(len(q)), j]
            z[a : a + 2048] = self.st[local[j], 2]
        blend = np.clip((d - self.w_r - 3.0) / 15.0, 0.0, 1.0)
        return z + self._profile(d) + blend * self._noise(xy), d

    # -- tiles ---------------------------------------------------------------------------------
    def _tile(self, key: tuple[int, int]) -> Mesh:
        if key in self._cache:
            self._cache.move_to_end(key)
            return self._cache[key]
        mesh = self._build_tile(key)
        self._cache[key] = mesh
        while len(self._cache) > self._cache_n:
            self._cache.popitem(last=False)
        return mesh

    def _build_tile(self, key: tuple[int, int]) -> Mesh:
        lo = np.array(key, float) * self.tile_m
        hi = lo + self.tile_m
        m = self.corridor
        sel = np.all((self.st[:, :2] > lo - m) & (self.st[:, :2] < hi + m), axis=1)
        local = np.flatnonzero(sel)
        if not len(local):
            return Mesh.concat([])
        b = _Builder()
        self._ground(b, lo, local)
        inside = local[np.all((self.st[local, :2] >= lo) & (self.st[local, :2] < hi), axis=1)]
        for i in inside:
            if self.first_pass[i]:
                self._objects(b, int(i), local)
        return b.mesh()

    def _ground(self, b: _Builder, lo: np.ndarray, local: np.ndarray) -> None:
        n = int(round(self.tile_m / self.step))
        g = np.arange(n + 1) * self.step
        X, Y = np.meshgrid(lo[0] + g, lo[1] + g, indexing="ij")
        xy = np.stack([X.ravel(), Y.ravel()], 1)
        z, d = self.ground_height(xy, local)
        V = np.c_[xy, z]
        ii, jj = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
        a = (ii * (n + 1) + jj).ravel()
        F = np.concatenate(
            [np.stack([a, a + n + 1, a + n + 2], 1), np.stack([a, a + n + 2, a + 1], 1)]
        )
        dc = d[F].mean(1)
        keep = dc < self.corridor
        F, dc = F[keep], dc[keep]
        road = dc < self.w_r
        off = {"highway": "grass", "country": "grass"}.get(self.kind, "concrete")
        for mask, mat in ((road, "asphalt"), (~road, off)):
            if mask.any():
                refl = MATERIALS[mat][0] * np.random.default_rng(
                    [self.seed, int(lo[0]) + 2**30, int(lo[1]) + 2**30, MATERIAL_ID[mat]]
                ).uniform(0.7, 1.4, mask.sum())
                b.v.append(V)
                b.f.append(F[mask] + b.n)
                b.r.append(refl.astype(np.float32))
                b.m.append(np.full(mask.sum(), MATERIAL_ID[mat], np.uint8))
                b.n += len(V)

    # -- objects -------------------------------------------------------------------------------
    def _place(self, i: int, side: int, lateral: float, along: float = 0.0):
        """Pose (R, t) of a local frame at station i: y away from the road on `side` (+1 left)."""
        t = self.tangent[i]
        n_out = side * np.array([-t[1], t[0]])
        x_loc = np.array([n_out[1], -n_out[0]])
        R = np.array([[x_loc[0], n_out[0], 0.0], [x_loc[1], n_out[1], 0.0], [0.0, 0.0, 1.0]])
        p = self.st[i, :2] + n_out * lateral + t * along
        return R, p

    def _clear_of_road(self, R, p, x0, x1, y0, y1, margin: float = 0.6) -> bool:
        corners = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1], [(x0 + x1) / 2, y0]])
        world = corners @ R[:2, :2].T + p
        return self.index.min_dist(world) > self.w_r + margin

    def _objects(self, b: _Builder, i: int, local: np.ndarray) -> None:
        rng = np.random.default_rng([self.seed, i])
        kind, w = self.kind, self.w_r
        if kind == "tunnel":
            self._tunnel(b, i)
            return
        if kind == "blocks":
            self._blocks(b, i, local, w)
            return
        for side in (1, -1):
            if kind == "urban":
                self._urban(b, rng, i, side, local, w)
            elif kind == "highway":
                self._highway(b, rng, i, side, local, w)
            else:
                self._country(b, rng, i, side, local, w)
        if i % 9 < 3:  # dashed lane line: 3 m of paint, 6 m gap
            R, p = self._place(i, 1, 1.6 if kind != "highway" else 3.0)
            z = self.st[i, 2] + 0.01
            b.add(*box((-0.5, -0.07, -0.02), (0.5, 0.07, 0)), "marking", None, (R, np.r_[p, z]))

    def _tunnel(self, b, i: int) -> None:
        """Walls and ceiling with nothing on them, no lane paint: along its axis the geometry
        holds no information, as in a long smooth road tunnel."""
        R, p = self._place(i, 1, 0.0)
        z = self.st[i, 2]
        half = 0.6  # stations lie 1 m apart: the pieces overlap into one surface
        side = self.w_r + TUNNEL_WALL_M
        h = TUNNEL_HEIGHT_M
        for y0 in (-side - 0.3, side):
            b.add(*box((-half, y0, -0.1), (half, y0 + 0.3, h)), "concrete", None, (R, np.r_[p, z]))
        b.add(*box((-half, -side, h), (half, side, h + 0.3)), "concrete", None, (R, np.r_[p, z]))

    def _blocks(self, b, i: int, local, w) -> None:
        """One street block, the same every BLOCK_PERIOD_M stations on both sides: a facade with
        windows, a lamp post, a low wall. A drive along it meets places that look alike but are
        not the same: the false loops a place recogniser must survive."""
        u = i % BLOCK_PERIOD_M
        for side in (1, -1):
            self._curb_and_edges(b, i, side, local, w)
            if u == 0:
                R, p = self._place(i, side, w + 3.0)
                if self._clear_of_road(R, p, -12.0, 12.0, -1.2, 12.0):
                    same = np.random.default_rng([self.seed, 11])  # every block draws alike
                    self._building(b, same, R, p, local, 24.0, 12.0, 12.0)
            elif u == 31:
                R, p = self._place(i, side, w + 0.6)
                self._pole(b, R, p, local)
            elif u == 34:
                R, p = self._place(i, side, w + 3.3)
                if self._clear_of_road(R, p, -3.0, 3.0, 0.0, 0.1):
                    self._put(b, R, p, local, box((-3.0, 0, 0), (3.0, 0.3, 1.2)), "concrete")
        if i % 10 < 3:  # dashed lane line: 3 m of paint, 7 m gap, four to a block
            R, p = self._place(i, 1, 1.6)
            z = self.st[i, 2] + 0.01
            b.add(*box((-0.5, -0.07, -0.02), (0.5, 0.07, 0)), "marking", None, (R, np.r_[p, z]))

    def _put(self, b, R, p, local, verts_faces, mat, refl=None, sink=0.0):
        v, f = verts_faces
        z0 = self.ground_height(p[None], local)[0][0] - sink
        b.add(v, f, mat, refl, (R, np.r_[p, z0]))

    def _curb_and_edges(self, b, i, side, local, w, rail=False):
        if i % 2:
            return
        R, p = self._place(i, side, w)
        z = self.st[i, 2]
        if rail:
            b.add(*box((-1.0, 0.4, 0.55), (1.0, 0.45, 0.85)), "rail", None, (R, np.r_[p, z]))
            if i % 4 == 0:
                b.add(*box((-0.07, 0.45, -0.3), (0.07, 0.6, 0.8)), "metal", None, (R, np.r_[p, z]))
        else:
            b.add(*box((-1.0, -0.1, -0.2), (1.0, 0.1, 0.15)), "curb", None, (R, np.r_[p, z]))
        b.add(*box((-1.0, -0.5, 0.0), (1.0, -0.38, 0.01)), "marking", None, (R, np.r_[p, z]))

    def _pole(self, b, R, p, local, height=6.0, lamp=True):
        self._put(b, R, p, local, prism(0.08, -0.3, height, 6), "metal")
        if lamp:
            self._put(b, R, p, local, box((-0.3, -1.6, height - 0.2), (0.3, 0.0, height)), "metal")

    def _tree(self, b, rng, R, p, local, scale=1.0):
        h = rng.uniform(2.0, 4.0) * scale
        self._put(b, R, p, local, prism(rng.uniform(0.12, 0.3) * scale, -0.3, h + 0.5, 7), "bark")
        r = rng.uniform(1.5, 3.0, 3) * scale * np.array([1.0, 1.0, 0.9])
        refl = float(np.clip(rng.normal(0.42, 0.07), 0.2, 0.7))
        self._put(b, R, p, local, blob(rng, r, (0, 0, h + r[2] * 0.8)), "foliage", refl)

    def _building(self, b, rng, R, p, local, length, depth, height):
        """A block whose road facade has floors, recessed windows and some balconies."""
        wall = float(np.clip(rng.normal(0.36, 0.1), 0.1, 0.8))
        rec = 0.25  # windows sit this far behind the facade
        self._put(
            b, R, p, local, box((-length / 2, rec, -1.0), (length / 2, depth, height)), "wall", wall
        )
        floors = max(1, int(height // 3.0))
        n_win = max(1, int(length // 2.6))
        pitch = length / n_win
        for k in range(floors + 1):  # horizontal bands between window rows
            z0 = -1.0 if k == 0 else 3.0 * k - 0.9
            z1 = 3.0 * k + 0.9 if k < floors else height
            self._put(
                b, R, p, local, box((-length / 2, 0, z0), (length / 2, rec, z1)), "wall", wall
            )
        for k in range(floors):
            for j in range(n_win + 1):  # pillars between windows
                x = -length / 2 + j * pitch
                lo_x = max(-length / 2, x - 0.45)
                hi_x = min(length / 2, x + 0.45)
                z0, z1 = 3.0 * k + 0.9, 3.0 * k + 2.1
                self._put(b, R, p, local, box((lo_x, 0, z0), (hi_x, rec, z1)), "wall", wall)
                if j < n_win:
                    wx = x + pitch / 2
                    self._put(
                        b,
                        R,
                        p,
                        local,
                        box(
                            (wx - pitch / 2 + 0.45, rec - 0.01, z0),
                            (wx + pitch / 2 - 0.45, rec, z1),
                        ),
                        "glass",
                    )
            if k >= 1 and rng.random() < 0.3:
                x = rng.uniform(-length / 2 + 2, length / 2 - 2)
                self._put(
                    b,
                    R,
                    p,
                    local,
                    box((x - 1.5, -1.2, 3.0 * k - 0.1), (x + 1.5, 0.0, 3.0 * k + 1.0)),
                    "concrete",
                )

    def _urban(self, b, rng, i, side, local, w):
        self._curb_and_edges(b, i, side, local, w)
        if i % 12 == 0 and rng.random() < 0.85:
            L, D, H = rng.uniform(8.0, 11.5), rng.uniform(8.0, 14.0), rng.uniform(6.0, 20.0)
            R, p = self._place(i, side, w + 3.0 + rng.exponential(5.0))
            if self._clear_of_road(R, p, -L / 2, L / 2, -1.2, D):
                self._building(b, rng, R, p, local, L, D, H)
        elif i % 12 == 0 and rng.random() < 0.6:
            R, p = self._place(i, side, w + 3.3)
            if self._clear_of_road(R, p, -5, 5, 0, 0.1):
                self._put(b, R, p, local, box((-5.5, 0, 0), (5.5, 0.06, 1.6)), "wood")
        if i % 6 == 3 and rng.random() < 0.3:
            R, p = self._place(i, side, w - 1.1)
            if self._clear_of_road(R, p, -2.4, 2.4, -0.9, 0.9, margin=-2.3):
                yaw = rng.normal(0, 0.04)
                c, s = np.cos(yaw), np.sin(yaw)
                Ry = R @ np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
                z0 = self.st[i, 2]
                car_mesh(rng, b, (Ry, np.r_[p, z0]))
        if i % 20 == 6 and rng.random() < 0.8:  # the next row of blocks behind, plain boxes
            L, D, H = rng.uniform(12.0, 20.0), rng.uniform(10.0, 20.0), rng.uniform(8.0, 25.0)
            R, p = self._place(i, side, w + 22.0 + rng.exponential(8.0))
            if self._clear_of_road(R, p, -L / 2, L / 2, -1.0, D, margin=3.0):
                wall = float(np.clip(rng.normal(0.36, 0.1), 0.1, 0.8))
                self._put(b, R, p, local, box((-L / 2, 0, -1.0), (L / 2, D, H)), "wall", wall)
        if i % 25 == 0 and (i // 25) % 2 == (side > 0):
            R, p = self._place(i, side, w + 0.6)
            self._pole(b, R, p, local)
        if i % 10 == 5 and rng.random() < 0.3:  # street trees on the sidewalk
            R, p = self._place(i, side, w + 1.8)
            self._tree(b, rng, R, p, local, 0.9)
        if i % 7 == 2 and rng.random() < 0.35:  # big trees in front yards and behind houses
            R, p = self._place(i, side, w + 4.0 + rng.exponential(8.0))
            if self._clear_of_road(R, p, -1, 1, -1, 1, margin=2.0):
                self._tree(b, rng, R, p, local, rng.uniform(1.2, 2.0))
        if i % 150 == 70 and side > 0:
            R, p = self._place(i, side, w + 0.8)
            self._put(b, R, p, local, prism(0.05, -0.3, 2.6, 6), "metal")
            self._put(b, R, p, local, box((-0.35, -0.02, 2.0), (0.35, 0.02, 2.6)), "sign")

    def _highway(self, b, rng, i, side, local, w):
        self._curb_and_edges(b, i, side, local, w, rail=True)
        if i % 9 < 3 and side < 0:
            R, p = self._place(i, -1, 3.0)
            b.add(
                *box((-0.5, -0.07, -0.02), (0.5, 0.07, 0.01)),
                "marking",
                None,
                (R, np.r_[p, self.st[i, 2] + 0.01]),
            )
        if i % 60 == 0 and (i // 60) % 2 == (side > 0):
            R, p = self._place(i, side, w + 1.5)
            self._pole(b, R, p, local, 10.0)
        if i % 250 == 120 and side < 0:
            R, p = self._place(i, side, w + 2.0)
            self._put(b, R, p, local, prism(0.1, -0.3, 5.0, 6), "metal")
            self._put(b, R, p, local, box((-1.5, -0.05, 2.5), (1.5, 0.05, 4.5)), "sign")
        if (i // 300) % 3 == (side > 0) and i % 4 == 0:  # noise barrier stretches
            R, p = self._place(i, side, w + 4.0)
            self._put(
                b,
                R,
                p,
                local,
                box((-2.05, 0, -0.5), (2.05, 0.2, 3.5)),
                "concrete",
                float(np.clip(rng.normal(0.3, 0.05), 0.1, 0.6)),
            )
        if rng.random() < 0.03:
            R, p = self._place(i, side, w + rng.uniform(12, 40))
            self._tree(b, rng, R, p, local, rng.uniform(0.8, 1.5))

    def _country(self, b, rng, i, side, local, w):
        if i % 2 == 0:
            R, p = self._place(i, side, w)
            b.add(
                *box((-1.0, -0.3, 0.0), (1.0, -0.18, 0.01)),
                "marking",
                None,
                (R, np.r_[p, self.st[i, 2]]),
            )
        if rng.random() < 0.08:
            R, p = self._place(i, side, w + rng.uniform(3.0, 35.0), rng.uniform(-0.5, 0.5))
            if rng.random() < 0.4:
                self._tree(b, rng, R, p, local, rng.uniform(0.8, 1.6))
            else:  # a bush
                r = rng.uniform(0.6, 1.5, 3)
                self._put(b, R, p, local, blob(rng, r, (0, 0, r[2] * 0.6)), "foliage")
        if (i // 200) % 2 == (side > 0) and i % 3 == 0:  # fence posts along a field
            R, p = self._place(i, side, w + 2.5)
            self._put(b, R, p, local, box((-0.05, -0.05, -0.3), (0.05, 0.05, 1.2)), "wood")
            if i % 6 == 0:
                self._put(b, R, p, local, box((-1.5, 0.0, 0.9), (1.5, 0.03, 1.0)), "wood")
        if i % 50 == 10 and side > 0:
            R, p = self._place(i, side, w + 4.0)
            self._pole(b, R, p, local, 8.0, lamp=False)
        if i % 40 == 0 and rng.random() < 0.08:
            L, D, H = rng.uniform(8, 14), rng.uniform(8, 12), rng.uniform(5, 9)
            R, p = self._place(i, side, w + rng.uniform(8.0, 25.0))
            if self._clear_of_road(R, p, -L / 2, L / 2, -1.2, D):
                self._building(b, rng, R, p, local, L, D, H)

    # -- scene ---------------------------------------------------------------------------------
    def static_scene(self, xy: np.ndarray, radius_m: float, margin_m: float = 30.0):
        """(RaycastingScene, Mesh) of the tiles within radius_m + margin_m of xy; cached."""
        xy = np.asarray(xy, float)[:2]
        if self._anchor is not None and np.linalg.norm(xy - self._anchor) < margin_m:
            return self._scene
        r = radius_m + 2 * margin_m
        k0 = np.floor((xy - r) / self.tile_m).astype(int)
        k1 = np.floor((xy + r) / self.tile_m).astype(int)
        keys = []
        for kx in range(k0[0], k1[0] + 1):
            for ky in range(k0[1], k1[1] + 1):
                c = np.clip(
                    xy, np.array([kx, ky]) * self.tile_m, (np.array([kx, ky]) + 1) * self.tile_m
                )
                if np.linalg.norm(c - xy) <= r:
                    keys.append((kx, ky))
        mesh = Mesh.concat([self._tile(k) for k in keys])
        scene = o3d.t.geometry.RaycastingScene()
        if len(mesh.triangles):
            scene.add_triangles(
                o3d.core.Tensor(mesh.vertices), o3d.core.Tensor(mesh.triangles.astype(np.uint32))
            )
        self._anchor, self._scene = xy, (scene, mesh)
        log.debug("scene around %s: %d tiles, %d triangles", xy, len(keys), len(mesh.triangles))
        return self._scene


class Traffic:
    """Other cars driving along the road path; their small scene is rebuilt for every scan."""

    LANES_M = {
        "urban": ((3.0, -1), (-3.0, 1)),
        "highway": ((-3.75, 1), (3.75, 1)),
        "country": ((3.0, -1),),
    }  # (lateral offset m, direction along the path)

    # Lanes (lateral offset m) a car travelling with the sensor keeps: its own (ahead or behind)
    # and the neighbours that drive the same way.
    CONVOY_LANES_M = {"urban": (0.0, -3.0), "highway": (0.0, 3.75, -3.75), "country": (0.0,)}

    def __init__(self, world: World, seed: int = 0, cars_per_km: float = 12.0, convoy: int = 0):
        rng = np.random.default_rng([seed, 99])
        length = len(world.st)  # stations are 1 m apart
        n = max(1, int(round(cars_per_km * length / 1000.0)))
        self.world = world
        lanes = self.LANES_M[world.kind]
        pick = rng.integers(0, len(lanes), n)
        self.lateral = np.array([lanes[k][0] for k in pick])
        self.direction = np.array([lanes[k][1] for k in pick], float)
        self.s0 = rng.uniform(0, length, n)
        vmax = 30.0 if world.kind == "highway" else 14.0
        self.speed = rng.uniform(0.4, 1.0, n) * vmax
        self.meshes = self._car_meshes([seed, 99], n)
        self._convoy(seed, convoy)

    @staticmethod
    def _car_meshes(seed: list[int], n: int) -> list[Mesh]:
        """n cars, each in its own frame (placed per scan), car k seeded by seed + [k]."""
        meshes = []
        for k in range(n):
            b = _Builder()
            car_mesh(np.random.default_rng([*seed, k]), b, None)
            meshes.append(b.mesh())
        return meshes

    def _convoy(self, seed: int, n: int) -> None:
        """Cars that keep pace with the sensor: the gap to each swings slowly, at most 3 m/s
        apart. The hard case for reading motion from a scene: a car that travels along looks
        like a part of the world that moved with the sensor, most of all one alongside (the
        shipped CNN-t read test log 08 0.12 m a scan short while a car passed 3 m beside it)."""
        rng = np.random.default_rng([seed, 98])  # apart from the other traffic's draws
        lanes = self.CONVOY_LANES_M[self.world.kind]
        self.c_lateral = np.array([lanes[k] for k in rng.integers(0, len(lanes), n)], float)
        own = self.c_lateral == 0.0
        # In the sensor's own lane a car stays 10-30 m ahead or behind (the swing leaves 7 m).
        g0 = np.where(
            own, rng.choice([-1.0, 1.0], n) * rng.uniform(10, 30, n), rng.uniform(-12, 12, n)
        )
        amp = np.where(own, np.minimum(rng.uniform(2, 8, n), np.abs(g0) - 7), rng.uniform(2, 8, n))
        self.c_gap, self.c_amp = g0, amp
        self.c_omega = rng.uniform(0.5, 3.0, n) / np.maximum(amp, 1.0)  # peak speed amp * omega
        self.c_phase = rng.uniform(0, 2 * np.pi, n)
        self.c_meshes = self._car_meshes([seed, 98], n)
        self._ego_station: int | None = None

    def convoy_gaps(self, t_s: float) -> np.ndarray:
        """Each convoy car's distance along the path ahead of the sensor (m) at time t_s."""
        return self.c_gap + self.c_amp * np.sin(self.c_omega * t_s + self.c_phase)

    def _ego_s(self, center: np.ndarray) -> float:
        """The sensor's (fractional) station: near the nearest station, on a revisit the pass
        that follows the scan before."""
        idx = self.world.index.near(center[:2])
        if not len(idx):
            idx = np.arange(len(self.world.st))
        d = np.linalg.norm(self.world.st[idx, :2] - center[:2], axis=1)
        if self._ego_station is not None:
            # Of the passes within 4 m of the nearest, the one closest to the last station; then
            # the nearest station on that pass.
            near = idx[d < d.min() + 4.0]
            pass_ = near[np.argmin(np.abs(near - self._ego_station))]
            on = np.abs(idx - pass_) <= 10
            idx, d = idx[on], d[on]
        i = int(idx[np.argmin(d)])
        self._ego_station = i
        # The fraction along the path from there: whole stations would make the car jitter.
        st = self.world.st
        j = min(i, len(st) - 2)
        seg = st[j + 1, :2] - st[j, :2]
        a = float(np.dot(center[:2] - st[j, :2], seg) / max(float(np.dot(seg, seg)), 1e-12))
        return float(np.clip(j + a, max(j - 1, 0), j + 1))

    def _pose(self, s: float, lateral: float, direction: float) -> tuple[np.ndarray, np.ndarray]:
        """Position and heading of a car at station s (fractional), lateral m left of the path."""
        st, tg = self.world.st, self.world.tangent
        i = int(s)
        a = s - i
        p = (1 - a) * st[i] + a * st[i + 1]
        t = tg[i] * direction
        n_left = np.array([-tg[i, 1], tg[i, 0]])
        p = p + np.r_[n_left * lateral, 0.0]
        return p, np.array([[t[0], -t[1], 0.0], [t[1], t[0], 0.0], [0.0, 0.0, 1.0]])

    @staticmethod
    def _placed(mesh: Mesh, p: np.ndarray, R: np.ndarray) -> Mesh:
        verts = mesh.vertices @ R.T.astype(np.float32) + p.astype(np.float32)
        return Mesh(verts, mesh.triangles, mesh.reflectivity, mesh.material)

    def scene(self, t_s: float, center: np.ndarray, radius_m: float):
        """(RaycastingScene, Mesh) of the cars within radius_m of center at time t_s, or None."""
        st = self.world.st
        s = self.s0 + self.direction * self.speed * t_s
        alive = (s >= 0) & (s < len(st) - 1)
        parts = []
        for k in np.flatnonzero(alive):
            p, R = self._pose(s[k], self.lateral[k], self.direction[k])
            if np.linalg.norm(p - center) <= radius_m:
                parts.append(self._placed(self.meshes[k], p, R))
        if self.c_meshes:
            s_c = self._ego_s(center) + self.convoy_gaps(t_s)
            for k, mesh in enumerate(self.c_meshes):
                if 0 <= s_c[k] < len(st) - 1:
                    parts.append(self._placed(mesh, *self._pose(s_c[k], self.c_lateral[k], 1.0)))
        if not parts:
            return None
        mesh = Mesh.concat(parts)
        scene = o3d.t.geometry.RaycastingScene()
        scene.add_triangles(
            o3d.core.Tensor(mesh.vertices), o3d.core.Tensor(mesh.triangles.astype(np.uint32))
        )
        return scene, mesh
