# SPDX-License-Identifier: MIT
"""Loop closure: place candidates between local maps from MapClosures' density-map descriptors
(Gupta et al. 2024, as KISS-SLAM uses them), each verified by small_gicp registration of the two
local maps, then checked for consistency with the odometry and with each other before they reach
the pose graph as robust between factors.

A local map is the thinned sweeps of a stretch of road (`local_map_distance_m` of odometry path)
in the frame of its first scan. The descriptor is a bird's-eye density image of the map, so a
place is found again whatever the drift of the odometry that led back to it; the odometry's drift
budget is what rejects a place that only looks the same (a street of repeated blocks).

The consistency check is the protection against a false loop, not the graph's robust kernel:
the odometry factors read sigmas of a millimetre and 1e-5 rad a step, far sharper than the drift
the odometry really has, so a loop that closes a true 1 m drift meets the same resistance as one
that pulls 40 m off, and Huber's bounded pull moves the map by metres for either (tested).
"""

from __future__ import annotations

import csv
import logging
from collections.abc import Iterable
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from cnnslam.geometry import inv_pose, rotation_angle
from cnnslam.mapping import first_per_voxel, voxel_keys
from cnnslam.registration import without_weak_directions

log = logging.getLogger(__name__)

CSV_COLUMNS = (
    "scan_i", "scan_j", "map_i", "map_j", "score", "overlap", "path_m", "correction_m",
    "correction_deg", "accepted", "reason",
)  # fmt: skip
ACCEPTED = "accepted"
QUANTUM_M = 0.005  # local maps are kept as int16 multiples of 5 mm (+-163 m around their frame)
RECENT_MAPS = 3  # MapClosures never proposes the maps just before the query (its own rule)


@dataclass
class LocalMap:
    """The sweeps of one stretch of road, voxel-thinned, in the frame of its first scan."""

    index: int  # its number among the local maps (the descriptor database's id)
    first: int  # scan index of its frame
    last: int  # scan index of its last sweep
    quantized: np.ndarray  # (N, 3) int16 multiples of QUANTUM_M: half the memory of float32

    @property
    def xyz(self) -> np.ndarray:
        return self.quantized.astype(np.float64) * QUANTUM_M


@dataclass
class Loop:
    """A candidate between two local maps and its verdict (one row of loops.csv)."""

    map_i: int  # the earlier local map
    map_j: int  # the later one, whose query found the earlier
    i: int  # scan of the earlier map's frame
    j: int  # scan of the later map's frame
    score: int  # descriptor inliers (matched density-map features that agree on one alignment)
    path_m: float  # odometry path between scans i and j
    overlap: float = float("nan")  # fraction of the smaller map matched after registration
    correction_m: float = float("nan")  # how far the loop moves scan j from the odometry's guess
    correction_deg: float = float("nan")
    accepted: bool = False
    reason: str = ""
    T: np.ndarray | None = None  # (4, 4) pose of scan j in the frame of scan i
    information: np.ndarray | None = None  # (6, 6) rotation then translation, right perturbation

    def row(self) -> list:
        return [
            self.i, self.j, self.map_i, self.map_j, self.score, f"{self.overlap:.3f}",
            f"{self.path_m:.1f}", f"{self.correction_m:.3f}", f"{self.correction_deg:.3f}",
            int(self.accepted), self.reason,
        ]  # fmt: skip


def path_lengths(poses: np.ndarray) -> np.ndarray:
    """Distance driven (m) from the first pose to each pose."""
    steps = np.linalg.norm(np.diff(poses[:, :3, 3], axis=0), axis=1)
    return np.concatenate([[0.0], np.cumsum(steps)])


def local_map_count(poses: np.ndarray, distance_m: float) -> int:
    """How many local maps build_local_maps cuts a drive of these poses into (at most)."""
    s = path_lengths(poses)
    count, first = 0, None
    for k in range(len(poses)):
        if first is None:
            first = k
        if s[k] - s[first] >= distance_m:
            count, first = count + 1, None
    return count + (first is not None)


def thinned(xyz: np.ndarray, voxel_m: float) -> np.ndarray:
    """The first point of each voxel."""
    _, first = first_per_voxel(voxel_keys(xyz, voxel_m))
    return xyz[first]


def build_local_maps(
    sweeps: Iterable[tuple[int, np.ndarray, np.ndarray]],
    poses: np.ndarray,
    distance_m: float,
    voxel_m: float,
) -> list[LocalMap]:
    """Sweeps (scan index, xyz in the sensor frame, intensity) cut into local maps of distance_m
    of path each, by the poses (K, 4, 4) of the odometry."""
    s = path_lengths(poses)
    maps: list[LocalMap] = []
    parts: list[Future] = []
    first = last = None

    def moved(xyz: np.ndarray, T: np.ndarray) -> np.ndarray:
        return thinned(np.asarray(xyz, np.float64) @ T[:3, :3].T + T[:3, 3], voxel_m)

    def finish() -> None:
        xyz = thinned(np.concatenate([p.result() for p in parts]), voxel_m)
        q = np.clip(np.round(xyz / QUANTUM_M), -32767, 32767).astype(np.int16)
        maps.append(LocalMap(len(maps), first, last, q))

    # Two threads move and thin the sweeps (numpy lets go of the GIL in its sorts and products)
    with ThreadPoolExecutor(2, thread_name_prefix="cnnslam-loops") as pool:
        for k, xyz, _ in sweeps:
            if k >= len(poses):
                break
            if first is None:
                first, to_map = k, inv_pose(poses[k])
            parts.append(pool.submit(moved, xyz, to_map @ poses[k]))
            last = k
            if s[k] - s[first] >= distance_m:
                finish()
                parts, first = [], None
        if parts:
            finish()  # the tail: even one sweep sees a place up to its range
    return maps


class LoopCloser:
    """Candidates from the descriptors of the local maps, verified by registration and by the
    odometry's drift budget; close() returns every candidate with its verdict."""

    def __init__(
        self,
        local_map_distance_m: float = 20.0,
        local_map_voxel_m: float = 0.5,
        density_map_resolution_m: float = 0.5,
        density_threshold: float = 0.05,
        hamming_distance_threshold: int = 40,
        min_descriptor_inliers: int = 5,
        max_candidates_per_map: int = 3,
        coarse_voxel_m: float = 1.0,
        coarse_correspondence_m: float = 3.0,
        fine_voxel_m: float = 0.5,
        fine_correspondence_m: float = 1.0,
        max_iterations: int = 30,
        num_neighbors: int = 10,
        min_overlap: float = 0.4,
        drift_fraction: float = 0.03,
        drift_base_m: float = 1.0,
        drift_deg_per_100m: float = 1.0,
        drift_base_deg: float = 2.0,
        descriptor_margin_m: float = 3.0,
        information_scale: float = 1.0,
        min_sigma_m: float = 1e-4,
        min_sigma_deg: float = 1e-4,
        degeneracy_ratio: float = 0.02,
        num_threads: int = 2,
    ) -> None:
        self.local_map_distance_m = local_map_distance_m
        self.local_map_voxel_m = local_map_voxel_m
        self.detector_config = {
            "density_map_resolution": density_map_resolution_m,
            "density_threshold": density_threshold,
            "hamming_distance_threshold": hamming_distance_threshold,
            "inliers_threshold": min_descriptor_inliers,
        }
        self.min_descriptor_inliers = min_descriptor_inliers
        self.max_candidates_per_map = max_candidates_per_map
        self.coarse = (coarse_voxel_m, coarse_correspondence_m)
        self.fine = (fine_voxel_m, fine_correspondence_m)
        self.max_iterations = max_iterations
        self.num_neighbors = num_neighbors
        self.min_overlap = min_overlap
        self.drift_fraction = drift_fraction
        self.drift_base_m = drift_base_m
        self.drift_deg_per_100m = drift_deg_per_100m
        self.drift_base_deg = drift_base_deg
        self.descriptor_margin_m = descriptor_margin_m
        self.information_scale = information_scale
        self.max_information_t = 1.0 / min_sigma_m**2
        self.max_information_r = 1.0 / np.radians(min_sigma_deg) ** 2
        self.degeneracy_ratio = degeneracy_ratio
        self.num_threads = num_threads

    def close(self, sweeps: Iterable, poses: np.ndarray) -> list[Loop]:
        """Every candidate among the local maps of the sweeps, with its verdict; poses are the
        odometry's (K, 4, 4), the sweeps (scan index, xyz, intensity) in the sensor frame."""
        if local_map_count(poses, self.local_map_distance_m) <= RECENT_MAPS + 1:
            # too short a drive for any map to have one older than the recent ones
            log.info("loops: the drive is too short to come back to a place")
            return []
        from map_closures.config import MapClosuresConfig
        from map_closures.map_closures import MapClosures

        maps = build_local_maps(sweeps, poses, self.local_map_distance_m, self.local_map_voxel_m)
        detector = MapClosures(MapClosuresConfig(**self.detector_config))
        s = path_lengths(poses)
        loops: list[Loop] = []
        for query in maps:
            # The database holds every earlier map; it never proposes the RECENT_MAPS before it.
            found = detector.get_closures(query.index, query.xyz)
            found = [c for c in found if c.number_of_inliers >= self.min_descriptor_inliers]
            found.sort(key=lambda c: -c.number_of_inliers)
            for c in found[: self.max_candidates_per_map]:
                ref = maps[c.source_id]
                loop = Loop(
                    ref.index, query.index, ref.first, query.first, int(c.number_of_inliers),
                    float(s[query.first] - s[ref.first]),
                )  # fmt: skip
                # The descriptor's pose maps the earlier map into the later one's frame.
                guess = inv_pose(np.asarray(c.pose, dtype=np.float64))
                odometry = inv_pose(poses[ref.first]) @ poses[query.first]
                self.verify(loop, ref, query, guess, odometry)
                loops.append(loop)
        self.check_consistency(loops, poses)
        log.info(
            "loops: %d local maps, %d candidates, %d accepted",
            len(maps),
            len(loops),
            sum(lp.accepted for lp in loops),
        )
        return loops

    def verify(
        self,
        loop: Loop,
        ref: LocalMap,
        query: LocalMap,
        guess: np.ndarray,
        odometry: np.ndarray,
    ) -> Loop:
        """The candidate's verdict: the query map registered onto the reference map from the
        descriptor's alignment guess (pose of query in ref), kept when the maps overlap (the
        consistency check, check_consistency, comes after)."""
        budget_m, _ = self.drift_budget(loop.path_m)
        # A descriptor alignment far beyond the budget is refused before any registration: the
        # repeated blocks of a street propose many such places.
        c_m, _ = correction(odometry, guess)
        if c_m > budget_m + self.descriptor_margin_m:
            loop.correction_m = c_m
            loop.reason = f"descriptor alignment {c_m:.1f} m off odometry (budget {budget_m:.1f})"
            return loop
        result = self._register(ref.xyz, query.xyz, guess)
        if result is None:
            loop.reason = "registration failed"
            return loop
        T, H, overlap = result
        loop.overlap = overlap
        loop.correction_m, loop.correction_deg = correction(odometry, T)
        if overlap < self.min_overlap:
            loop.reason = f"overlap {overlap:.2f} below {self.min_overlap:.2f}"
            return loop
        loop.accepted, loop.reason = True, ACCEPTED
        loop.T, loop.information = T, self._information(H)
        return loop

    def within_drift_budget(self, loop: Loop, odometry: np.ndarray) -> Loop:
        """The loop refused where it moves scan j from the odometry's relative pose (j in the
        frame of i) farther than the odometry can have drifted over the path between them."""
        if not loop.accepted:
            return loop
        budget_m, budget_deg = self.drift_budget(loop.path_m)
        loop.correction_m, loop.correction_deg = correction(odometry, loop.T)
        if loop.correction_m > budget_m:
            reason = f"correction {loop.correction_m:.2f} m over drift budget {budget_m:.2f}"
        elif loop.correction_deg > budget_deg:
            reason = f"correction {loop.correction_deg:.2f} deg over drift budget {budget_deg:.2f}"
        else:
            return loop
        return refuse(loop, reason)

    def check_consistency(self, loops: list[Loop], poses: np.ndarray) -> list[Loop]:
        """The accepted loops checked against the odometry poses (K, 4, 4) and each other; the
        refused ones keep their verdict and reason, the rest stay accepted.

        Each loop alone: its correction within the drift budget of the path between its ends.
        Loops together (pairwise consistency, Mangelson et al. 2018, PCM): two loops and the
        odometry between their ends make a cycle that is the identity when both are true; it
        may be off only by the drift of its two odometry legs, which are short where two loops
        join the same two stretches of road. The largest set of mutually consistent loops is
        kept; where several tie, only the loops common to all of them."""
        s = path_lengths(poses)
        for lp in loops:
            self.within_drift_budget(lp, inv_pose(poses[lp.i]) @ poses[lp.j])
        accepted = [lp for lp in loops if lp.accepted]
        if len(accepted) < 2:
            return loops
        n = len(accepted)
        agree = np.eye(n, dtype=bool)
        for a in range(n):
            for b in range(a + 1, n):
                agree[a, b] = agree[b, a] = self._pair_consistent(
                    accepted[a], accepted[b], poses, s
                )
        keep = set.intersection(*map(set, maximum_cliques(agree)))
        for k, lp in enumerate(accepted):
            if k not in keep:  # then it disagrees with at least one loop of the kept set
                against = [f"{o.i}-{o.j}" for m, o in enumerate(accepted) if not agree[k, m]]
                refuse(lp, "inconsistent with loops " + " ".join(against[:3]))
        return loops

    def _pair_consistent(self, a: Loop, b: Loop, poses: np.ndarray, s: np.ndarray) -> bool:
        """Whether the cycle i_a -> i_b (odometry), -> j_b (loop b), -> j_a (odometry), -> i_a
        (loop a reversed) closes within the drift budget of its two odometry legs."""

        def odometry(x: int, y: int) -> np.ndarray:
            return inv_pose(poses[x]) @ poses[y]

        cycle = inv_pose(a.T) @ odometry(a.i, b.i) @ b.T @ odometry(b.j, a.j)
        legs_m = abs(s[b.i] - s[a.i]) + abs(s[a.j] - s[b.j])
        budget_m, budget_deg = self.drift_budget(legs_m)
        off_m = float(np.linalg.norm(cycle[:3, 3]))
        off_deg = float(np.degrees(rotation_angle(cycle[:3, :3])))
        return off_m <= budget_m and off_deg <= budget_deg

    def drift_budget(self, path_m: float) -> tuple[float, float]:
        """How far (m, deg) the odometry may have drifted over path_m of driving."""
        return (
            self.drift_base_m + self.drift_fraction * path_m,
            self.drift_base_deg + self.drift_deg_per_100m * path_m / 100.0,
        )

    def _register(self, target: np.ndarray, source: np.ndarray, guess: np.ndarray):
        """(T_target_source, Hessian, overlap) of GICP coarse then fine, or None."""
        import small_gicp

        T = guess
        for voxel_m, corr_m in (self.coarse, self.fine):
            tgt, tree = small_gicp.preprocess_points(
                target, voxel_m, num_neighbors=self.num_neighbors, num_threads=self.num_threads
            )
            src, _ = small_gicp.preprocess_points(
                source, voxel_m, num_neighbors=self.num_neighbors, num_threads=self.num_threads
            )
            if tgt.size() < 10 or src.size() < 10:
                return None
            res = small_gicp.align(
                tgt, src, tree, init_T_target_source=T, registration_type="GICP",
                max_correspondence_distance=corr_m, num_threads=self.num_threads,
                max_iterations=self.max_iterations,
            )  # fmt: skip
            T = np.asarray(res.T_target_source)
        overlap = min(res.num_inliers / max(min(tgt.size(), src.size()), 1), 1.0)
        return T, np.asarray(res.H), float(overlap)

    def _information(self, H: np.ndarray) -> np.ndarray:
        """The registration's information, scaled down where a direction reads sharper than
        the min_sigma floors.

        Under the graph's Huber kernel a loop bends the odometry chain only where it pulls
        harder than one step's factor holds (each step's IMU rotation and registration read
        sigmas of 1e-5 rad and a millimetre), so a loop must be sharper than a step; the floors
        stop the Hessian of a 100k-point map pair from claiming micrometres beyond that."""
        info = 0.5 * (H + H.T) * self.information_scale
        top_t = np.linalg.eigvalsh(info[3:, 3:]).max()
        top_r = np.linalg.eigvalsh(info[:3, :3]).max()
        scale = min(1.0, self.max_information_t / top_t, self.max_information_r / top_r)
        info, _ = without_weak_directions(info * scale, self.degeneracy_ratio)
        log.debug("loop sigmas (rad, m): %s", np.sqrt(1.0 / np.linalg.eigvalsh(info)))
        return info


def refuse(loop: Loop, reason: str) -> Loop:
    """The loop's verdict turned to refused, with the reason; it gives no factor."""
    loop.accepted, loop.reason = False, reason
    loop.information = None
    return loop


def maximum_cliques(agree: np.ndarray) -> list[list[int]]:
    """Every largest set of vertices that all agree pairwise (Bron-Kerbosch with pivoting);
    agree is a symmetric (n, n) boolean matrix."""
    n = len(agree)
    neighbours = [{int(u) for u in np.flatnonzero(agree[v])} - {v} for v in range(n)]
    best: list[list[int]] = []

    def expand(r: set, p: set, x: set) -> None:
        nonlocal best
        if not p and not x:
            if not best or len(r) > len(best[0]):
                best = [sorted(r)]
            elif len(r) == len(best[0]):
                best.append(sorted(r))
            return
        pivot = max(p | x, key=lambda u: len(neighbours[u] & p))
        for v in list(p - neighbours[pivot]):
            expand(r | {v}, p & neighbours[v], x & neighbours[v])
            p = p - {v}
            x = x | {v}

    expand(set(), set(range(n)), set())
    return best


def correction(odometry: np.ndarray, measured: np.ndarray) -> tuple[float, float]:
    """How far (m, deg) a measured relative pose moves the end of the odometry's one."""
    C = inv_pose(odometry) @ measured
    return float(np.linalg.norm(C[:3, 3])), float(np.degrees(rotation_angle(C[:3, :3])))


def write_loops_csv(path, loops: list[Loop]) -> None:
    """Every candidate and its verdict, one row each, written atomically."""
    from cnnslam.io.atomic import atomic_write

    with atomic_write(path) as f:
        w = csv.writer(f)
        w.writerow(CSV_COLUMNS)
        for loop in loops:
            w.writerow(loop.row())


def loop_closer(cfg) -> LoopCloser:
    """The LoopCloser of a LoopsConfig."""
    return LoopCloser(
        local_map_distance_m=cfg.local_map_distance_m,
        local_map_voxel_m=cfg.local_map_voxel_m,
        density_map_resolution_m=cfg.density_map_resolution_m,
        density_threshold=cfg.density_threshold,
        hamming_distance_threshold=cfg.hamming_distance_threshold,
        min_descriptor_inliers=cfg.min_descriptor_inliers,
        max_candidates_per_map=cfg.max_candidates_per_map,
        coarse_voxel_m=cfg.coarse_voxel_m,
        coarse_correspondence_m=cfg.coarse_correspondence_m,
        fine_voxel_m=cfg.fine_voxel_m,
        fine_correspondence_m=cfg.fine_correspondence_m,
        max_iterations=cfg.max_iterations,
        num_neighbors=cfg.num_neighbors,
        min_overlap=cfg.min_overlap,
        drift_fraction=cfg.drift_fraction,
        drift_base_m=cfg.drift_base_m,
        drift_deg_per_100m=cfg.drift_deg_per_100m,
        drift_base_deg=cfg.drift_base_deg,
        descriptor_margin_m=cfg.descriptor_margin_m,
        information_scale=cfg.information_scale,
        min_sigma_m=cfg.min_sigma_m,
        min_sigma_deg=cfg.min_sigma_deg,
        degeneracy_ratio=cfg.degeneracy_ratio,
        num_threads=cfg.threads,
    )
