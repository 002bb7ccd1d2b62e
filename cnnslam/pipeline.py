# SPDX-License-Identifier: MIT
"""The mapping job: log -> odometry (CNN + IMU, registration) -> pose graph -> map, results."""

from __future__ import annotations

import collections
import contextlib
import json
import logging
import queue
import signal
import threading
import time
from collections import defaultdict
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from cnnslam import odometry
from cnnslam.config import Config, dump_config
from cnnslam.errors import InputError
from cnnslam.io.atomic import atomic_write
from cnnslam.io.registry import open_log
from cnnslam.io.trajectory import write_kitti_poses, write_tum
from cnnslam.lidar.rings import RingFiller
from cnnslam.mapping import ScanStore, deskew, thin_indices, thin_scan, voxel_map
from cnnslam.topview import TOP_VIEW_FILE

log = logging.getLogger(__name__)


@dataclass
class MapSummary:
    """What a mapping run did, as written to summary.json."""

    log: str
    output: str
    scans: int = 0
    distance_m: float = 0.0
    wall_s: float = 0.0
    scans_per_s: float = 0.0
    stage_s: dict = field(default_factory=dict)
    map_points: int = 0
    rings: str | None = None  # where the ring index came from
    translation_source: str = "CNN-t"
    cnn_steps: int = 0  # steps whose translation the CNN-t read (with registration: the blind ones)
    rotation_source: dict = field(default_factory=dict)
    registered: int | None = None  # steps whose registration was accepted (None: off)
    degenerate: int = 0  # registered steps along whose weak direction the CNN and IMU held
    loops: dict | None = None  # candidates, accepted loops, their largest correction (None: off)
    optimizer: dict = field(default_factory=dict)
    warnings: list = field(default_factory=list)
    interrupted: bool = False
    evaluation: dict | None = None

    def format(self) -> str:
        """A few lines for the terminal."""
        stages = ", ".join(
            f"{STAGES.get(k, k)} {v:.2f}" for k, v in self.stage_s.items() if v >= 0.005
        )
        sources = ", ".join(f"{k} {v}" for k, v in self.rotation_source.items())
        lines = [
            f"mapped {self.scans} scans, {self.distance_m:.1f} m, in {self.wall_s:.1f} s "
            f"({self.scans_per_s:.1f} scans/s); map {self.map_points} points",
            f"seconds per stage: {stages}",
            f"translation from {self.translation_source}, rotation from {sources}; rings from "
            f"{self.rings}",
        ]
        if self.registered is not None:
            lines.append(
                f"registration accepted for {self.registered} of {self.scans - 1} steps"
                + (f" ({self.degenerate} degenerate)" if self.degenerate else "")
            )
        if self.evaluation:
            e = self.evaluation
            kitti = (
                f"KITTI t_err {e['t_err_pct']:.2f} %, r_err {e['r_err_deg_100m']:.3f} deg/100m"
                if e["kitti_segments"]
                else f"no KITTI t_err (the drive, {e['gt_distance_m']:.0f} m, is under 100 m)"
            )
            lines.append(f"against ground truth: {kitti}, ATE {e['ate_rmse_m']:.3f} m")
        if self.loops is not None:
            lp = self.loops
            lines.append(
                f"loops: {lp['accepted']} of {lp['candidates']} candidates accepted, largest "
                f"correction {lp['largest_correction_m']:.2f} m"
            )
        if self.interrupted:
            lines.append("interrupted: results hold the scans finished before the stop")
        lines.append(f"results in {self.output}")
        return "\n".join(lines)


# The stages of summary.stage_s, as the terminal names them.
STAGES = {
    "read": "reading the log",
    "load": "loading models",
    "encode": "encoding",
    "cnn": "CNN-t",
    "rotation": "rotation",
    "refine": "CNN-t refinement",
    "register": "registration",
    "graph": "graph building",
    "thin": "sweeps thinned for registration and map (by the reader)",
    "keep": "map sweeps de-skewed and stored (beside the odometry)",
    "map": "map building",
    "optimize": "optimisation",
    "write": "writing results",
    "loops": "loop closure",
}


class _Timer:
    """Accumulates seconds per stage."""

    def __init__(self) -> None:
        self.seconds: dict[str, float] = defaultdict(float)

    @contextlib.contextmanager
    def __call__(self, stage: str):
        t0 = time.perf_counter()
        try:
            yield
        finally:
            self.seconds[stage] += time.perf_counter() - t0


class Mapper:
    """Offline map building from one log: CNN + IMU odometry refined by registration (paper
    Sec. IV and beyond), the pose graph optimised, the scans mapped by the optimised poses."""

    def __init__(self, config: Config, log_path: str | Path, out_dir: str | Path, progress=None):
        self.config = config
        self.log_path = Path(log_path)
        self.out_dir = Path(out_dir)
        self.progress = progress
        self.timer = _Timer()
        self.summary = MapSummary(log=str(self.log_path), output=str(self.out_dir))
        self._stop_requested = False  # set by the first Ctrl-C: stop reading, keep the rest

    def run(self) -> MapSummary:
        """Odometry, optimisation, map and results, in that order."""
        t0 = time.perf_counter()
        with _deferred_interrupt(self), contextlib.ExitStack() as stack:
            stack.callback(self._close_registration)
            self._open_log()
            self._build_odometry()
            self._run_odometry()
            self._close_loops()
            self._optimize()
            self._build_map()
            self._evaluate()
            self._write_results()
            self.summary.wall_s = time.perf_counter() - t0
            self._write_summary()
        return self.summary

    # Steps -------------------------------------------------------------------------------------

    def _open_log(self) -> None:
        cfg = self.config.input
        if not self.log_path.exists():
            raise InputError(f"{self.log_path}: log not found")
        if self.out_dir.exists() and not self.out_dir.is_dir():
            raise InputError(f"{self.out_dir}: expected a results folder, but it is a file")
        with self.timer("read"):
            self.reader = open_log(
                self.log_path,
                lidar_topic=cfg.lidar_topic,
                imu_topic=cfg.imu_topic,
                gt_topic=cfg.gt_topic,
            )
        # The registration's process starts while the IMU is read
        self._registration = None
        if self.config.odometry.registration:
            self._registration = odometry.registration(self.config.registration, process=True)
        with self.timer("read"):
            self.imu = self.reader.imu()
            self.gt = self.reader.ground_truth()
        self.out_dir.mkdir(parents=True, exist_ok=True)

    def _build_odometry(self) -> None:
        """The models, the rotation source, the registration and the graph of the config."""
        from cnnslam.graph import pose_graph
        from cnnslam.imu import imu_rotations

        cfg = self.config
        with self.timer("load"):
            self.graph = pose_graph(cfg.graph, cfg.imu)
            # The CNN-t and its refiner load on first need (seconds of torch): with registration,
            # only a step the geometry cannot fix asks for them.
            self._translation = odometry.OnDemand(self._load_translation)
            refiner = odometry.OnDemand(self._load_refiner)
            imu = imu_rotations(cfg.imu, self.imu, cfg.odometry.rotation_sigma_floor_rad)
            networks = odometry.NetworkRotations(
                cfg.model.rotation_checkpoint, cfg.model.rotation_classifiers, cfg.model.threads
            )
            self.rotations = odometry.RotationSource(imu, networks, warn=self._warn)
            reg = self._registration
            self.ring_filler = RingFiller(cfg.input.sensor)
        if imu is None:
            self._warn("the log has no IMU topic: rotation comes from the rotation network")
        self.odometry = odometry.Odometry(
            self.graph,
            self._translation,
            self.rotations,
            registration=reg,
            refiner=refiner,
            use_gravity=cfg.imu.use_gravity,
            gravity_sigma_rad=cfg.imu.gravity_sigma_rad,
            imu_preintegration=cfg.graph.imu_mode == "preintegration",
            translation_sigma_floor_m=cfg.odometry.translation_sigma_floor_m,
            fallback_sigma_m=cfg.odometry.fallback_sigma_m,
            warn=self._warn,
            timer=self.timer,
        )

    def _timed_load(self, load, *args):
        with self.timer("load"):
            return load(self.config.model, *args)

    def _load_translation(self):
        """The CNN-t (the shipped one of the sensor's beam count unless one is named), or None
        where it cannot read this sensor (see _check_sensor)."""
        rings = self.ring_filler.n_rings
        return self._check_sensor(self._timed_load(odometry.translation_model, rings))

    def _load_refiner(self):
        first = self._translation.get()
        return None if first is None else self._timed_load(odometry.translation_refiner, first)

    def _run_odometry(self) -> None:
        """The one pass over the log: each scan's step, and its sweep kept for the map."""
        # The kept sweeps make the map and the local maps of loop closure.
        keep = self.config.output.write_map or self.config.loops.enabled
        keeper = _MapKeeper(self) if keep else None
        self._store = keeper.store if keeper else None
        thinning = _thinning(self.config, keep)
        try:
            scans = self._timed_iter(self._scans(thinning), "read")
            following = next(scans, None)
            while following is not None:
                scan, points = following
                if self._stop_requested:
                    raise KeyboardInterrupt
                if len(self.odometry.stamps_ns) == 0 and self.config.model.checkpoint:
                    self._translation.get()  # a model the user named: checked at once
                step = self.odometry.step(scan, points)
                following = next(scans, None)
                if following is not None:  # its registration preprocesses beside the graph's
                    self.odometry.prepare_next(*following)
                if self.config.graph.mode == "incremental":
                    with self.timer("graph"):
                        self.graph.update()
                if keeper is not None:
                    keeper.keep(step, points)
                if self.progress is not None:
                    self.progress(step.index + 1, self._expected_scans())
        except KeyboardInterrupt:
            self.summary.interrupted = True
            log.warning("interrupted after %d scans: finishing with those", len(self.stamps_ns))
        finally:
            self._close_registration()  # its worker process is done
            if keeper is not None:
                keeper.close()  # every queued sweep stored (or its error raised)
        if len(self.stamps_ns) < 2:
            raise InputError(f"{self.log_path}: fewer than two usable scans, nothing to map")
        self.summary.scans = len(self.stamps_ns)
        self.summary.rotation_source = dict(self.rotations.counts)
        self.summary.rings = self.ring_filler.method
        if self.odometry.registration is not None:
            self.summary.registered = self.odometry.registered
            self.summary.degenerate = self.odometry.degenerate
        self.summary.cnn_steps = self.odometry.cnn_steps
        if self.odometry.cnn_steps:
            self.summary.translation_source = "CNN-t"
        elif self.odometry.registration is not None:
            self.summary.translation_source = "registration"
        else:
            self.summary.translation_source = "constant velocity"

    def _check_sensor(self, translation):
        """A CNN-t trained for another beam count cannot read this sensor: the translation
        prior becomes constant velocity (the registration and the IMU carry the odometry)."""
        rings = translation.encoder().n_rings
        n = self.ring_filler.n_rings
        adapted = getattr(translation, "adapted", None)
        if n is not None and n != rings and adapted is not None:
            raise InputError(
                f"{translation.path}: adapted for {rings}-beam scans "
                f"({', '.join(adapted.get('sensor') or ['?'])}), {self.log_path.name} has {n} "
                "beams; adapt a model on this sensor's logs (cnnslam adapt), or map without it"
            )
        if n is not None and n != rings:
            self._warn(
                f"the CNN-t reads {rings}-beam scans, this sensor has {n} beams: translation "
                "prior from constant velocity"
            )
            return None
        return translation

    def _close_registration(self) -> None:
        if getattr(self, "_registration", None) is not None:
            self._registration.close()

    @property
    def stamps_ns(self) -> list[int]:
        return self.odometry.stamps_ns

    def _scans(self, thinning: tuple[float, float, float] | None):
        """Scans of the log after the configured skip, up to max_scans, with rings filled, each
        with its sweep thinned (voxel m, range gate m) for registration and map (or itself)."""
        cfg = self.config.input
        n_used = 0
        for k, scan in enumerate(self.reader):
            if k < cfg.skip_scans:
                continue
            if cfg.max_scans is not None and n_used >= cfg.max_scans:
                break
            if len(scan) < cfg.min_points_per_scan:
                self._warn(f"scans with fewer than {cfg.min_points_per_scan} points skipped")
                continue
            n_used += 1
            scan = self.ring_filler(scan)
            if thinning is None:
                yield scan, scan
                continue
            with self.timer("thin"):
                points = scan.select(thin_indices(scan.xyz, *thinning))
            yield scan, points

    def _close_loops(self) -> None:
        """Where the drive comes back to a place: candidates between the local maps of the kept
        sweeps, verified by registration and the odometry's drift budget, every one in
        loops.csv, the accepted ones as loop factors of the graph."""
        self.loop_edges: list[tuple[int, int]] = []
        cfg = self.config.loops
        if not cfg.enabled:
            return
        from cnnslam.loops import loop_closer, write_loops_csv

        with self.timer("loops"):
            loops = loop_closer(cfg).close(self._store, self.graph.poses())
            accepted = [lp for lp in loops if lp.accepted]
            for lp in accepted:
                self.graph.add_relative(lp.i, lp.j, lp.T, lp.information)
            write_loops_csv(self.out_dir / "loops.csv", loops)
        self.loop_edges = [(lp.i, lp.j) for lp in accepted]
        self.summary.loops = {
            "candidates": len(loops),
            "accepted": len(accepted),
            "largest_correction_m": max((lp.correction_m for lp in accepted), default=0.0),
            "largest_correction_deg": max((lp.correction_deg for lp in accepted), default=0.0),
        }

    def _optimize(self) -> None:
        with self.timer("optimize"):
            self.summary.optimizer = self.graph.optimize()
            self.poses = self.graph.poses()
        steps = np.linalg.norm(np.diff(self.poses[:, :3, 3], axis=0), axis=1)
        self.summary.distance_m = float(steps.sum())

    def _build_map(self) -> None:
        """The kept sweeps moved by their optimised poses into the voxel map."""
        if self._store is None:
            return
        if not self.config.output.write_map:  # kept for loop closure only
            self._store.close()
            return
        self.voxel_map = vm = voxel_map(self.config.mapping)
        sweeps = ((xyz, i, self.poses[k]) for k, xyz, i in self._store if k < len(self.poses))
        try:
            with self.timer("map"), ThreadPoolExecutor(2, thread_name_prefix="cnnslam-map") as pool:
                for voxels in _in_order(pool, lambda a: vm.voxelise(*a), sweeps):
                    vm.add_voxels(*voxels)
        finally:
            self._store.close()
        self.summary.map_points = len(self.voxel_map)

    def _evaluate(self) -> None:
        """Score against the log's ground truth when it has one (LiDAR frame, first scan origin)."""
        if self.gt is None or len(self.gt) < 2:
            return
        from cnnslam.evaluation.summary import ground_truth_at, quick_evaluation

        self.gt_poses = ground_truth_at(self.gt, np.asarray(self.stamps_ns))
        self.summary.evaluation = quick_evaluation(self.gt_poses, self.poses)

    def _write_results(self) -> None:
        out = self.out_dir
        xyz, intensity = self.voxel_map.points() if self.config.output.write_map else (None, None)
        with self.timer("write"), ThreadPoolExecutor(1, thread_name_prefix="cnnslam-png") as pool:
            picture = None
            if self.config.output.write_picture:  # drawn beside the writing of the rest
                picture = pool.submit(self._write_top_view, out / TOP_VIEW_FILE, xyz)
            write_kitti_poses(out / "poses_kitti.txt", self.poses)
            write_tum(out / "poses_tum.txt", np.asarray(self.stamps_ns), self.poses)
            with atomic_write(out / "config.yaml") as f:
                f.write(dump_config(self.config))
            if xyz is not None and len(xyz):
                from cnnslam.io.ply import colorize, write_ply

                color = self.config.mapping.color
                values = intensity if color == "intensity" else xyz[:, 2]
                write_ply(out / "map.ply", xyz, intensity=intensity, rgb=colorize(values, color))
            if picture is not None:
                picture.result()  # written, or its error raised

    def _write_top_view(self, path: Path, map_xyz: np.ndarray | None) -> None:
        from cnnslam.topview import top_view  # Pillow loads on first need

        gt = getattr(self, "gt_poses", None)
        top_view(path, self.poses, map_xyz, gt, getattr(self, "loop_edges", None))

    def _write_summary(self) -> None:
        """summary.json last: its presence says the run finished (all the rest is in place)."""
        self.summary.stage_s = {k: round(v, 3) for k, v in self.timer.seconds.items()}
        self.summary.scans_per_s = self.summary.scans / max(self.summary.wall_s, 1e-9)
        with atomic_write(self.out_dir / "summary.json") as f:
            json.dump(self.summary.__dict__, f, indent=2, default=float)

    # Helpers -----------------------------------------------------------------------------------

    def _timed_iter(self, iterable, stage: str):
        """Items of iterable read ahead by a thread (decoding overlaps the maths); the time spent
        waiting for them is charged to stage."""
        it = _prefetch(iterable, depth=4)
        while True:
            with self.timer(stage):
                try:
                    item = next(it)
                except StopIteration:
                    return
            yield item

    def _expected_scans(self) -> int | None:
        n = getattr(self.reader, "num_scans", None)
        if n is None:
            return self.config.input.max_scans
        n = max(n - self.config.input.skip_scans, 0)
        return min(n, self.config.input.max_scans or n)

    def _warn(self, message: str) -> None:
        """Warnings go to the log once and into the summary with a count."""
        for w in self.summary.warnings:
            if w["message"] == message:
                w["count"] += 1
                return
        log.warning(message)
        self.summary.warnings.append({"message": message, "count": 1})


def _in_order(pool, fn, items, ahead: int = 4):
    """fn over items on the pool's threads, the results in order, at most `ahead` items read
    before their turn (pool.map would read them all first)."""
    todo: collections.deque = collections.deque()
    for item in items:
        todo.append(pool.submit(fn, item))
        if len(todo) > ahead:
            yield todo.popleft().result()
    while todo:
        yield todo.popleft().result()


def _thinning(cfg: Config, keep: bool) -> tuple[float, float, float] | None:
    """Voxel (m) and range gate (m) of the one thinning every sweep gets, for the registration
    (voxels at most half its own, so the means of its voxels barely move) and the map."""
    parts = []
    if cfg.odometry.registration:
        r = cfg.registration
        parts.append((r.downsample_m / 2, r.min_range_m, r.max_range_m))
    if keep:
        m = cfg.mapping
        parts.append((m.voxel_size_m, m.min_range_m, m.max_range_m))
    if not parts:
        return None
    return min(p[0] for p in parts), min(p[1] for p in parts), max(p[2] for p in parts)


class _MapKeeper:
    """Each thinned sweep de-skewed with its step's motion (the first with the second step's,
    so it waits for it), cut to the map's voxels and range, and stored by a worker thread whose
    numpy work overlaps the odometry and the reader. The odometry's motion, not the optimised
    one: the two differ by millimetres over a sweep, and one read of the log is saved."""

    def __init__(self, mapper: Mapper) -> None:
        self.cfg = mapper.config.mapping
        self.timer = mapper.timer
        self.stamps_ns = mapper.odometry.stamps_ns
        self.store = ScanStore(mapper.out_dir, self.cfg.max_range_m)
        self._worker = _Worker(self._store_sweep, "cnnslam-map-keeper")
        self._first = None

    def keep(self, step, scan) -> None:
        if step.motion is None:
            self._first = scan
            return
        i = step.index
        todo = [(0, self._first), (i, scan)] if i == 1 else [(i, scan)]
        period_s = max((scan.stamp_ns - self.stamps_ns[i - 1]) * 1e-9, 1e-3)
        for k, sc in todo:
            if k % self.cfg.scan_stride == 0:
                self._worker.put((k, sc, step.motion, period_s))
        self._first = None

    def close(self) -> None:
        self._worker.close()

    def _store_sweep(self, item) -> None:
        k, scan, motion, period_s = item
        cfg = self.cfg
        with self.timer("keep"):
            xyz = scan.xyz
            if cfg.deskew and scan.point_time is not None:
                xyz = deskew(xyz, scan.point_time, motion, scan_period_s=period_s)
            kept = thin_scan(
                xyz, scan.intensity, cfg.voxel_size_m, cfg.min_range_m, cfg.max_range_m
            )
            self.store.append(k, *kept)


def _prefetch(iterable, depth: int = 4):
    """Iterate in a background thread, handing items (and its exception) over a bounded queue."""
    q: queue.Queue = queue.Queue(maxsize=depth)
    done = object()
    stop = threading.Event()

    def work():
        try:
            for item in iterable:
                while not stop.is_set():
                    try:
                        q.put(item, timeout=0.1)
                        break
                    except queue.Full:
                        continue
                if stop.is_set():
                    return
            q.put(done)
        except BaseException as e:  # handed to the consumer, raised there
            q.put(e)

    thread = threading.Thread(target=work, daemon=True, name="cnnslam-reader")
    thread.start()
    try:
        while True:
            item = q.get()
            if item is done:
                return
            if isinstance(item, BaseException):
                raise item
            yield item
    finally:
        stop.set()


class _Worker:
    """One background thread applying fn to the items put, in order, over a bounded queue.
    close() waits for the queue to drain and raises the first error fn raised."""

    def __init__(self, fn, name: str, depth: int = 4) -> None:
        self._q: queue.Queue = queue.Queue(maxsize=depth)
        self._error: BaseException | None = None
        self._fn = fn
        self._thread = threading.Thread(target=self._run, daemon=True, name=name)
        self._thread.start()

    def _run(self) -> None:
        while True:
            item = self._q.get()
            if item is _Worker._END:
                return
            if self._error is None:
                try:
                    self._fn(item)
                except BaseException as e:  # raised in the caller by put() or close()
                    self._error = e

    def put(self, item) -> None:
        if self._error is not None:
            raise self._error
        self._q.put(item)

    def close(self) -> None:
        if self._thread.is_alive():
            self._q.put(_Worker._END)
            self._thread.join()
        if self._error is not None:
            raise self._error

    _END = object()


@contextlib.contextmanager
def _deferred_interrupt(mapper: Mapper):
    """The first Ctrl-C ends the odometry pass at a scan boundary, so the graph stays whole and
    the scans done so far are still optimised, mapped and written; a second one stops at once."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum, frame):
        if mapper._stop_requested:
            raise KeyboardInterrupt
        mapper._stop_requested = True
        log.warning("Ctrl-C: finishing with the scans read so far (again to stop at once)")

    previous = signal.signal(signal.SIGINT, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
