# SPDX-License-Identifier: MIT
"""The mapping job: log -> CNN translations + IMU rotations -> pose graph -> map, results folder."""

from __future__ import annotations

import contextlib
import ctypes
import json
import logging
import queue
import signal
import threading
import time
from collections import defaultdict, deque
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from cnnslam import factories
from cnnslam.config import Config, dump_config
from cnnslam.errors import InputError
from cnnslam.geometry import make_pose
from cnnslam.io.atomic import atomic_write
from cnnslam.io.registry import open_log
from cnnslam.io.trajectory import write_kitti_poses, write_tum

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
    rotation_source: dict = field(default_factory=dict)
    optimizer: dict = field(default_factory=dict)
    warnings: list = field(default_factory=list)
    interrupted: bool = False
    evaluation: dict | None = None

    def format(self) -> str:
        """A few lines for the terminal."""
        stages = ", ".join(f"{k} {v:.2f}s" for k, v in self.stage_s.items())
        lines = [
            f"mapped {self.scans} scans, {self.distance_m:.1f} m, in {self.wall_s:.1f} s "
            f"({self.scans_per_s:.1f} scans/s); map {self.map_points} points",
            f"stages: {stages}",
            f"rotation from: {self.rotation_source}",
        ]
        if self.evaluation:
            e = self.evaluation
            lines.append(
                f"against ground truth: KITTI t_err {e['t_err_pct']:.2f} %, "
                f"r_err {e['r_err_deg_100m']:.3f} deg/100m, ATE {e['ate_rmse_m']:.3f} m"
            )
        if self.interrupted:
            lines.append("interrupted: results hold the scans finished before the stop")
        lines.append(f"results in {self.output}")
        return "\n".join(lines)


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
    """Offline map building from one log (paper Sec. IV: CNN odometry with IMU rotations)."""

    def __init__(self, config: Config, log_path: str | Path, out_dir: str | Path, progress=None):
        self.config = config
        self.log_path = Path(log_path)
        self.out_dir = Path(out_dir)
        self.progress = progress
        self.timer = _Timer()
        self.summary = MapSummary(log=str(self.log_path), output=str(self.out_dir))
        self.stamps_ns: list[int] = []
        self.rotation_source: dict[str, int] = defaultdict(int)
        self._stop_requested = False  # set by the first Ctrl-C: stop reading, keep the rest

    def run(self) -> MapSummary:
        """Odometry, optimisation, map and results, in that order."""
        t0 = time.perf_counter()
        _pin_malloc_thresholds()
        with _deferred_interrupt(self):
            self._open_log()
            self._load_models()
            self._estimate_odometry()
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
        with self.timer("read"):
            self.reader = open_log(
                self.log_path,
                lidar_topic=cfg.lidar_topic,
                imu_topic=cfg.imu_topic,
                gt_topic=cfg.gt_topic,
            )
            self.imu = self.reader.imu()
            self.gt = self.reader.ground_truth()
        self.out_dir.mkdir(parents=True, exist_ok=True)

    def _load_models(self) -> None:
        with self.timer("load"):
            self.translation_model = factories.translation_model(self.config.model)
            self.encoder = self.translation_model.encoder()
            self.refiner = factories.translation_refiner(self.config.model, self.translation_model)
            self.rotation_model = None  # loaded on first need: logs with an IMU never pay for it
            self.classifier = None
            self.ring_filler = factories.ring_filler(self.config.input)
            self.graph = factories.pose_graph(self.config.graph)
            self.imu_rotations = (
                factories.imu_rotations(self.config.imu, self.imu) if self.imu is not None else None
            )
        if self.imu_rotations is None:
            self._warn("the log has no IMU topic: rotation comes from the rotation network")

    def _scans(self):
        """Scans of the log after the configured skip, up to max_scans, with rings filled."""
        cfg = self.config.input
        n_used = 0
        it = iter(self.reader)
        for k, scan in enumerate(it):
            if k < cfg.skip_scans:
                continue
            if cfg.max_scans is not None and n_used >= cfg.max_scans:
                break
            if len(scan) < cfg.min_points_per_scan:
                self._warn(f"scans with fewer than {cfg.min_points_per_scan} points skipped")
                continue
            n_used += 1
            yield self.ring_filler(scan)

    def _estimate_odometry(self) -> None:
        """The one pass over the log: a translation and a rotation factor per step, and each
        sweep deskewed with its step's motion, thinned and kept for the map (_keep_for_map)."""
        T_prev = np.eye(4)
        self._recent: deque[np.ndarray] = deque(maxlen=8)  # encoded frames for the rotation net
        self._prev_scan = None  # the classifiers' M_{n-1} is encoded from it on demand
        # The refined motions of the last N steps, which warp the older frames.
        self._steps: deque[np.ndarray] = deque(
            maxlen=self.refiner.n_previous if self.refiner else 1
        )
        self._store = None
        if self.config.output.write_map:
            self._store = factories.scan_store(self.out_dir, self.config.mapping)
            self._keeper = _Worker(self._store_sweep, "cnnslam-map-keeper")
            self._first_scan = None
        try:
            for scan in self._timed_iter(self._scans(), "read"):
                if self._stop_requested:
                    raise KeyboardInterrupt
                i = len(self.stamps_ns)
                with self.timer("encode"):
                    image = self.encoder.encode_scan(scan)
                    self._recent.append(image)
                with self.timer("cnn"):
                    pred = self.translation_model.push(image)
                with self.timer("rotation"):  # IMU, or the networks without one
                    rotation = self._rotation(i, scan) if i > 0 else None
                if self.refiner is not None and i > 0:
                    with self.timer("refine"):
                        pred = (self._refined(pred[0], rotation[0]), pred[1])
                with self.timer("graph"):
                    if i == 0:
                        self.graph.add_pose(0, np.eye(4))  # anchored by the graph's prior
                    else:
                        t, t_cov = pred
                        R, R_cov = rotation
                        T_prev = T_prev @ make_pose(R, t)
                        self.graph.add_pose(i, T_prev)
                        self.graph.add_rotation(i - 1, i, R, R_cov)
                        self.graph.add_translation(i - 1, i, t, t_cov)
                        self._add_gravity(i, scan.stamp_ns, t)
                        self._add_imu_factor(i, scan.stamp_ns)
                    if self.config.graph.mode == "incremental":
                        self.graph.update()
                if self._store is not None:
                    step = None if i == 0 else make_pose(rotation[0], pred[0])
                    self._keep_for_map(i, scan, step)
                self.stamps_ns.append(scan.stamp_ns)
                self._prev_scan = scan
                if self.progress is not None:
                    self.progress(i + 1, self._expected_scans())
        except KeyboardInterrupt:
            self.summary.interrupted = True
            log.warning("interrupted after %d scans: finishing with those", len(self.stamps_ns))
        finally:
            if self._store is not None:
                self._keeper.close()  # every queued sweep stored (or its error raised)
        if len(self.stamps_ns) < 2:
            raise InputError(f"{self.log_path}: fewer than two usable scans, nothing to map")
        self.summary.scans = len(self.stamps_ns)
        self.summary.rotation_source = dict(self.rotation_source)

    def _refined(self, t: np.ndarray, R: np.ndarray) -> np.ndarray:
        """The newest step's translation refined on the older frames warped by the estimates
        (nn.models.refine_translations); the first N - 1 steps keep the first pass's."""
        from cnnslam.nn.models import refine_translations  # torch stays out of the io paths

        self._steps.append(make_pose(R, t))
        n = self.refiner.n_previous
        if len(self._steps) < n:
            return t
        frames = np.stack(list(self._recent)[-(n + 1) :])
        steps = np.concatenate([np.eye(4)[None], np.stack(self._steps)])
        refined = refine_translations(self.refiner, frames, steps)[-1]
        self._steps[-1] = refined
        return refined[:3, 3].copy()

    def _keep_for_map(self, i: int, scan, step: np.ndarray | None) -> None:
        """Deskew sweep i with the motion of its step (the first sweep with the second step's,
        so it waits for it), thin it and store it. The odometry's motion, not the optimised
        one: the two differ by millimetres over a sweep, and one read of the log is saved."""
        cfg = self.config.mapping
        if step is None:
            self._first_scan = scan
            return
        todo = [(0, self._first_scan), (i, scan)] if i == 1 else [(i, scan)]
        period_s = max((scan.stamp_ns - self.stamps_ns[i - 1]) * 1e-9, 1e-3)
        for k, sc in todo:
            if k % cfg.scan_stride == 0:
                self._keeper.put((k, sc, step, period_s))
        self._first_scan = None

    def _store_sweep(self, item) -> None:
        """Worker thread: its numpy work overlaps the CNN and the reader (both free the GIL)."""
        k, scan, step, period_s = item
        cfg = self.config.mapping
        with self.timer("thin"):
            xyz = scan.xyz
            if cfg.deskew and scan.point_time is not None:
                xyz = factories.deskew(xyz, scan.point_time, step, period_s)
            self._store.append(k, *factories.thin_scan(xyz, scan.intensity, cfg))

    def _rotation(self, i: int, scan):
        """Relative rotation of step i-1 -> i: IMU when it covers the step, else the networks."""
        if self.imu_rotations is not None:
            result = self.imu_rotations.between(self.stamps_ns[i - 1], scan.stamp_ns)
            if result is not None:
                self.rotation_source["imu"] += 1
                return result
            self._warn("IMU gap: rotation of the step from the rotation network")
        if not self.config.model.rotation_classifiers:
            self.rotation_source["network"] += 1
            return self._network_rotation()
        # Sec. III-C: candidates of scan i's points against the fine matrix of scan i-1.
        if self.classifier is None:
            self.classifier = factories.classifier_rotation_model(self.config.model)
        self.rotation_source["classifier"] += 1
        prev = self.classifier.encoder().encode_scan(self._prev_scan)
        probs = self.classifier.axis_probabilities(prev, scan.xyz, scan.intensity, scan.ring)
        if len(probs) == 3:
            return self.classifier.estimate(probs)
        return self.classifier.estimate_with(probs, *self._network_rotation())

    def _network_rotation(self):
        """CNN-R's rotation of the newest step, from the recent encoded frames."""
        if self.rotation_model is None:
            self.rotation_model = factories.rotation_model(self.config.model)
        n1 = self.rotation_model.n_previous + 1
        frames = list(self._recent)[-n1:]
        frames = [frames[0]] * (n1 - len(frames)) + frames  # warm-up: repeat the oldest
        return self.rotation_model.predict(np.stack(frames))

    def _add_imu_factor(self, i: int, stamp_ns: int) -> None:
        """Full-IMU mode (beyond the paper): a preintegrated ImuFactor with velocity and bias."""
        if self.imu_rotations is None or self.config.graph.imu_mode != "preintegration":
            return
        t0 = self.stamps_ns[i - 1]
        if self.imu_rotations.between(t0, stamp_ns) is not None:
            pim = self.imu_rotations.preintegrated(t0, stamp_ns)
            self.graph.add_imu_preintegrated(i - 1, i, pim)

    def _add_gravity(self, i: int, stamp_ns: int, t: np.ndarray) -> None:
        """Roll/pitch factors for scans i-1 and i from the accelerometer; the world is the first
        scan's frame, whose measured gravity is the reference. t (the step's translation) gives
        the velocity that removes the centripetal acceleration of turns."""
        if self.imu_rotations is None or not self.config.imu.use_gravity:
            return
        dt = (stamp_ns - self.stamps_ns[i - 1]) * 1e-9
        v = np.asarray(t) / max(dt, 1e-3)
        for k, stamp in ((0, self.stamps_ns[0]), (i, stamp_ns)) if i == 1 else ((i, stamp_ns),):
            g = self.imu_rotations.gravity(stamp, velocity_m_s=v)
            if k == 0:
                self._g_world = g if g is not None else np.array([0.0, 0.0, -1.0])
                self.imu_rotations.g_world = self._g_world
            if g is not None:
                self.graph.add_gravity(
                    k, g, self.config.imu.gravity_sigma_rad, g_dir_in_world=self._g_world
                )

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
        self.voxel_map = factories.voxel_map(self.config.mapping)
        try:
            with self.timer("map"):
                for k, xyz, intensity in self._store:
                    if k < len(self.poses):
                        self.voxel_map.add_scan(xyz, intensity, self.poses[k])
        finally:
            self._store.close()
        self.summary.map_points = len(self.voxel_map)

    def _evaluate(self) -> None:
        """Score against the log's ground truth when it has one (LiDAR frame, first scan origin)."""
        if self.gt is None or len(self.gt) < 2:
            return
        self.gt_poses = factories.ground_truth_at(self.gt, np.asarray(self.stamps_ns))
        self.summary.evaluation = factories.quick_evaluation(self.gt_poses, self.poses)

    def _write_results(self) -> None:
        out = self.out_dir
        with self.timer("write"):
            write_kitti_poses(out / "poses_kitti.txt", self.poses)
            write_tum(out / "poses_tum.txt", np.asarray(self.stamps_ns), self.poses)
            with atomic_write(out / "config.yaml") as f:
                f.write(dump_config(self.config))
            if self.config.output.write_map and len(self.voxel_map):
                xyz, intensity = self.voxel_map.points()
                factories.write_map(out / "map.ply", xyz, intensity, self.config.mapping.color)
            if self.config.output.write_picture:
                xyz = self.voxel_map.points()[0] if self.config.output.write_map else None
                gt = getattr(self, "gt_poses", None)
                factories.top_view(out / "map_topview.png", self.poses, xyz, gt)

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


def _pin_malloc_thresholds() -> None:
    """Fix glibc's mmap threshold at 32 MB instead of letting it grow after the first freed
    multi-MB scan buffer (it would then serve every scan from the heap, which fragments: RSS grew
    ~1.5 MB a scan on a 4541-scan log). Not lower: below a scan's size every temporary array is
    a fresh mmap whose pages the kernel zeroes, a third of the run in system time."""
    try:
        libc = ctypes.CDLL("libc.so.6")
    except OSError:  # not glibc: nothing to do
        return
    M_TRIM_THRESHOLD, M_MMAP_THRESHOLD = -1, -3
    libc.mallopt(M_MMAP_THRESHOLD, 32 << 20)
    libc.mallopt(M_TRIM_THRESHOLD, 64 << 20)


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


def run_demo(out_dir: str | Path, seconds: float = 12.0, progress=None) -> MapSummary:
    """Simulate a short urban drive with the HDL-64E and map it with the shipped model."""
    from cnnslam.config import Config
    from cnnslam.simulation import simulate_log

    out_dir = Path(out_dir)
    log_path = out_dir / "demo.mcap"
    if not log_path.exists():
        simulate_log(
            log_path,
            world="urban",
            sensor="hdl64e",
            imu_grade="oxts-rt3003",
            seconds=seconds,
            seed=7,
            progress=progress,
        )
    return Mapper(Config(), log_path, out_dir, progress=progress).run()
