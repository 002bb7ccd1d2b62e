# SPDX-License-Identifier: MIT
"""Scan-to-local-map registration (small_gicp VGICP): the step the CNN and IMU predicted, made
exact where the geometry allows, with the Hessian that tells where it does not."""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from cnnslam.geometry import inv_pose, rotation_angle

log = logging.getLogger(__name__)

SIZE_HISTORY = 20  # scans whose median size is the usual one (a lasting change of scene is)


@dataclass
class Registered:
    """One accepted registration: the scan's pose in the map frame and its information."""

    T: np.ndarray  # (4, 4) pose of the scan in the world (map) frame
    information: np.ndarray  # (6, 6) rotation then translation, right perturbation of T
    inliers: float  # fraction of the scan's points with a correspondence in the map
    degenerate: int = 0  # translation directions the geometry does not fix (a tunnel's axis)
    weak: np.ndarray | None = None  # (3, degenerate) those directions, in the scan's frame


class Registration:
    """De-skewed scans against a Gaussian voxel map of the recent scans, in the world frame.

    The map forgets voxels no scan has touched for `map_horizon_scans` insertions, so its memory
    is bounded by the area of the last few hundred metres. A result is rejected (None) when the scan
    holds far fewer points than the recent ones, when few of them found the map, or when it
    lands far from the prediction: the caller then keeps the prediction.
    """

    def __init__(
        self,
        downsample_m: float = 0.6,
        map_voxel_m: float = 1.0,
        map_horizon_scans: int = 100,
        min_range_m: float = 2.0,
        max_range_m: float = 100.0,
        max_correspondence_m: float = 1.0,
        max_iterations: int = 20,
        num_neighbors: int = 10,
        min_inlier_fraction: float = 0.3,
        max_jump_m: float = 2.0,
        max_jump_deg: float = 5.0,
        information_scale: float = 1.0,
        degeneracy_ratio: float = 0.01,
        min_point_share: float = 0.25,
        num_threads: int = 2,
    ) -> None:
        import small_gicp

        self._sg = small_gicp
        self.downsample_m = downsample_m
        self.min_range_m = min_range_m
        self.max_range_m = max_range_m
        self.max_correspondence_m = max_correspondence_m
        self.max_iterations = max_iterations
        self.num_neighbors = num_neighbors
        self.min_inlier_fraction = min_inlier_fraction
        self.max_jump_m = max_jump_m
        self.max_jump_rad = np.radians(max_jump_deg)
        self.information_scale = information_scale
        self.degeneracy_ratio = degeneracy_ratio
        self.min_point_share = min_point_share
        self.num_threads = num_threads
        self.map_voxel_m = map_voxel_m
        self.map_horizon_scans = map_horizon_scans
        self._map = self._new_map()
        self._empty = True
        self._cloud = None  # the last preprocessed scan, inserted by update()
        self._weak = np.zeros((3, 0))  # its open translation directions
        self._prepared = 0  # what the prepare() of post_prepare() returned
        self.last_rejection: str | None = None
        self._sizes: list[int] = []  # the points of the last scans prepared, this one last
        self.sparse = ""  # why the prepared scan holds too few points to register, if it does

    def _new_map(self):
        m = self._sg.GaussianVoxelMap(self.map_voxel_m)
        m.set_lru(horizon=self.map_horizon_scans, clear_cycle=10)
        return m

    def restart(self, first: np.ndarray, xyz: np.ndarray) -> None:
        """The map made again of the first scan at the origin, and xyz prepared for update()
        instead of the scan prepared last (both de-skewed). Scans 0 and 1 go into the map before
        any motion is known to de-skew them: once the first step is, they are put back
        straight."""
        self._map = self._new_map()
        self._map.insert(self._preprocess(first), np.eye(4))
        self._empty = False
        self._cloud = self._preprocess(xyz)

    def _preprocess(self, xyz: np.ndarray):
        """The scan downsampled, with each point's covariance (GICP) and normal (degeneracy)."""
        r = np.linalg.norm(xyz, axis=1)
        keep = (r > self.min_range_m) & (r < self.max_range_m)
        pts = np.asarray(xyz[keep], dtype=np.float64)
        sg, th = self._sg, self.num_threads
        cloud = sg.voxelgrid_sampling(pts, self.downsample_m, num_threads=th)
        tree = sg.KdTree(cloud, num_threads=th)
        sg.estimate_normals_covariances(
            cloud, tree, num_neighbors=self.num_neighbors, num_threads=th
        )
        return cloud

    def register(self, xyz: np.ndarray, guess: np.ndarray) -> Registered | None:
        """The pose of the (de-skewed) scan xyz in the map, started from guess; None when the
        map is empty or the result is rejected (the reason in last_rejection)."""
        self.prepare(xyz)
        return self.align(guess)

    def prepare(self, xyz: np.ndarray) -> int:
        """Preprocess the (de-skewed) scan for align() and update(); the number of translation
        directions its surfaces leave open, known before aligning (the CNN is asked there);
        `sparse` says whether it holds too few points to be registered at all."""
        self._cloud = self._preprocess(xyz)
        n = self._cloud.size()
        usual = int(np.median(self._sizes)) if self._sizes else 0
        self._sizes = [*self._sizes[-SIZE_HISTORY + 1 :], n]
        # A sensor blinded for a sweep (a truck alongside): what little it saw fits the map
        # somewhere, and an unconstrained fit errs by decimetres
        self.sparse = f"{n}, the recent scans {usual}" if n < self.min_point_share * usual else ""
        self._weak = weak_directions(self._cloud.normals()[:, :3], self.degeneracy_ratio)
        return self._weak.shape[1]

    def post_prepare(self, xyz: np.ndarray) -> None:
        """prepare(xyz), its answer kept for prepared(): in a worker process (RegistrationProcess)
        it runs while the caller goes on."""
        self._prepared = self.prepare(xyz)

    def prepared(self) -> int:
        """What the prepare() of post_prepare() returned."""
        return self._prepared

    def align(self, guess: np.ndarray) -> Registered | None:
        """The pose of the prepared scan in the map, started from guess; None when the map is
        empty or the result is rejected (the reason in last_rejection)."""
        self.last_rejection = None
        n = self._cloud.size()
        if self._empty or n == 0:
            return None
        if self.sparse:
            self.last_rejection = f"few points in the scan ({self.sparse})"
            return None
        res = self._sg.align(
            self._map,
            self._cloud,
            init_T_target_source=np.asarray(guess, dtype=np.float64),
            max_correspondence_distance=self.max_correspondence_m,
            num_threads=self.num_threads,
            max_iterations=self.max_iterations,
        )
        T = np.asarray(res.T_target_source)
        inliers = res.num_inliers / max(n, 1)
        jump = inv_pose(guess) @ T
        if inliers < self.min_inlier_fraction:
            self.last_rejection = "few points matched the local map"
        elif np.linalg.norm(jump[:3, 3]) > self.max_jump_m:
            self.last_rejection = "far from the prediction (translation)"
        elif rotation_angle(jump[:3, :3]) > self.max_jump_rad:
            self.last_rejection = "far from the prediction (rotation)"
        if self.last_rejection is not None:
            return None
        H = np.asarray(res.H) * self.information_scale
        information = without_directions(0.5 * (H + H.T), self._weak)
        degenerate = self._weak.shape[1]
        return Registered(T, information, inliers, degenerate, self._weak)

    def update(self, T: np.ndarray) -> None:
        """Add the scan last given to register() to the map at its final pose T."""
        if self._cloud is None:
            return
        self._map.insert(self._cloud, np.asarray(T, dtype=np.float64))
        self._empty = False
        self._cloud = None


def weak_directions(normals: np.ndarray, ratio: float) -> np.ndarray:
    """Unit translation directions (3, k) that almost no surface faces: eigenvectors of the
    scatter of the scan's normals whose eigenvalue is under ratio times the largest.

    A translation along d is seen only by surfaces whose normal has a component along d. In a
    smooth tunnel the normals' scatter along the axis is 0.003 of the largest (the normals'
    noise), on a highway with guard-rail posts 0.03, in streets above 0.2. GICP's own Hessian
    cannot tell these apart: its regularised covariances give every in-plane direction a floor
    of information (tunnel 0.003, highway 0.006 of the largest).
    """
    w, V = np.linalg.eigh(normals.T @ normals)
    return V[:, w < ratio * w.max()]


def without_directions(H: np.ndarray, weak: np.ndarray) -> np.ndarray:
    """The information H (rotation then translation) with nothing left along the translation
    directions `weak` (3, k): what the geometry cannot see is left to the CNN and the IMU
    (degeneracy-aware odometry, as in Zhang, Kaess and Singh 2016)."""
    if weak.shape[1] == 0:
        return H
    P = np.eye(6)
    P[3:, 3:] -= weak @ weak.T
    out = P @ H @ P
    # A trace of information keeps the factor's noise model invertible: along the removed
    # directions a sigma a thousand times the strongest translation's.
    out += np.eye(6) * 1e-6 * np.linalg.eigvalsh(H[3:, 3:]).max()
    return 0.5 * (out + out.T)


def without_weak_directions(H: np.ndarray, ratio: float) -> tuple[np.ndarray, int]:
    """H without the translation directions whose own eigenvalue is under ratio times the
    largest, and their count: for results whose points' normals are not at hand (the map-to-map
    registrations of loops, where the floor of GICP's information matters less)."""
    w, V = np.linalg.eigh(H[3:, 3:])
    weak = V[:, w < ratio * w.max()]
    return without_directions(H, weak), weak.shape[1]


class RegistrationProcess:
    """A Registration run in a worker process (cnnslam.worker), with the same methods: small_gicp
    holds the GIL for the whole of each call (8 ms a scan of a 64-beam sweep), which in the
    mapper's own process would stop the reader decoding the next scan and the map keeper
    storing the last. update(), restart() and post_prepare() are sent without waiting for
    them."""

    def __init__(self, **kwargs) -> None:
        from cnnslam.worker import ProcessWorker

        self._worker = ProcessWorker("cnnslam.registration:Registration", kwargs, "registration")
        self.sparse = ""
        self.last_rejection: str | None = None

    def restart(self, first: np.ndarray, xyz: np.ndarray) -> None:
        self._worker.post("restart", np.asarray(first), np.asarray(xyz))

    def register(self, xyz: np.ndarray, guess: np.ndarray) -> Registered | None:
        self.prepare(xyz)
        return self.align(guess)

    def prepare(self, xyz: np.ndarray) -> int:
        weak, self.sparse = self._worker.call("prepare", np.asarray(xyz), after=("sparse",))
        return weak

    def post_prepare(self, xyz: np.ndarray) -> None:
        self._worker.post("prepare", np.asarray(xyz), after=("sparse",))

    def prepared(self) -> int:
        weak, self.sparse = self._worker.wait()
        return weak

    def align(self, guess: np.ndarray) -> Registered | None:
        result, self.last_rejection = self._worker.call(
            "align", np.asarray(guess), after=("last_rejection",)
        )
        return result

    def update(self, T: np.ndarray) -> None:
        self._worker.post("update", np.asarray(T))

    def close(self) -> None:
        """Ends the worker process, once it has done what was sent."""
        self._worker.close()
