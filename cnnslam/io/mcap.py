# SPDX-License-Identifier: MIT
"""MCAP logs and rosbag2 MCAP folders: Scans, IMU samples and ground-truth poses in and out."""

from __future__ import annotations

import heapq
import io
import logging
import os
import struct
from collections import Counter
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError as _LibMcapError
from mcap.reader import NonSeekingReader, SeekingReader
from mcap.records import Channel, Chunk, Message, MessageIndex, Schema
from mcap.stream_reader import StreamReader, breakup_chunk
from mcap.writer import CompressionType
from mcap_ros2.decoder import DecoderFactory
from mcap_ros2.writer import Writer as Ros2Writer

from cnnslam.errors import McapError, PointCloudError
from cnnslam.geometry import matrix_to_quat, quat_to_matrix
from cnnslam.io.atomic import atomic_target
from cnnslam.io.pointcloud2 import decode_pointcloud2, encode_pointcloud2, header_stamp_ns
from cnnslam.types import GroundTruth, ImuSamples, Scan

log = logging.getLogger(__name__)

POINTCLOUD2 = "sensor_msgs/msg/PointCloud2"
IMU = "sensor_msgs/msg/Imu"
POSE_STAMPED = "geometry_msgs/msg/PoseStamped"
ODOMETRY = "nav_msgs/msg/Odometry"
MAGIC = b"\x89MCAP0\r\n"
_FOOTER_OPCODE, _FOOTER_SIZE = 0x02, 1 + 8 + 8 + 8 + 4  # opcode, length, two offsets, crc
# Scans whose header stamps are out of order by less than this many messages are re-sorted.
REORDER_WINDOW = 16
# What decoding a damaged CDR buffer can raise: it never escapes as a traceback.
_DECODE_ERRORS = (
    PointCloudError,
    _LibMcapError,
    struct.error,
    ValueError,
    IndexError,
    KeyError,
    TypeError,
    UnicodeDecodeError,
    AttributeError,
)

_SEP = "=" * 80 + "\n"
_TIME = "MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n"
_HEADER = "MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n"
_VECTOR3 = "MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n"
_POINT = "MSG: geometry_msgs/Point\nfloat64 x\nfloat64 y\nfloat64 z\n"
_QUAT = "MSG: geometry_msgs/Quaternion\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 w\n"
_POSE = (
    "MSG: geometry_msgs/Pose\ngeometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n"
)
_POINTFIELD = (
    "MSG: sensor_msgs/PointField\nuint8 INT8=1\nuint8 UINT8=2\nuint8 INT16=3\nuint8 UINT16=4\n"
    "uint8 INT32=5\nuint8 UINT32=6\nuint8 FLOAT32=7\nuint8 FLOAT64=8\n"
    "string name\nuint32 offset\nuint8 datatype\nuint32 count\n"
)


def _msgdef(main: str, *deps: str) -> str:
    """A ROS 2 message definition with its dependencies, as `ros2 bag record` stores it."""
    return main + "".join(_SEP + d for d in deps)


# Full definitions (ROS 2 Humble), so any ROS 2 tool can decode the log without the packages.
MSGDEFS: dict[str, str] = {
    POINTCLOUD2: _msgdef(
        "std_msgs/Header header\nuint32 height\nuint32 width\nsensor_msgs/PointField[] fields\n"
        "bool is_bigendian\nuint32 point_step\nuint32 row_step\nuint8[] data\nbool is_dense\n",
        _HEADER,
        _TIME,
        _POINTFIELD,
    ),
    IMU: _msgdef(
        "std_msgs/Header header\ngeometry_msgs/Quaternion orientation\n"
        "float64[9] orientation_covariance\ngeometry_msgs/Vector3 angular_velocity\n"
        "float64[9] angular_velocity_covariance\ngeometry_msgs/Vector3 linear_acceleration\n"
        "float64[9] linear_acceleration_covariance\n",
        _HEADER,
        _TIME,
        _QUAT,
        _VECTOR3,
    ),
    POSE_STAMPED: _msgdef(
        "std_msgs/Header header\ngeometry_msgs/Pose pose\n", _HEADER, _TIME, _POSE, _POINT, _QUAT
    ),
    ODOMETRY: _msgdef(
        "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\n"
        "geometry_msgs/TwistWithCovariance twist\n",
        _HEADER,
        _TIME,
        "MSG: geometry_msgs/PoseWithCovariance\ngeometry_msgs/Pose pose\nfloat64[36] covariance\n",
        _POSE,
        _POINT,
        _QUAT,
        "MSG: geometry_msgs/TwistWithCovariance\ngeometry_msgs/Twist twist\n"
        "float64[36] covariance\n",
        "MSG: geometry_msgs/Twist\ngeometry_msgs/Vector3 linear\ngeometry_msgs/Vector3 angular\n",
        _VECTOR3,
    ),
}
_COMPRESSION = {
    "zstd": CompressionType.ZSTD,
    "lz4": CompressionType.LZ4,
    "none": CompressionType.NONE,
}


def _stamp(ns: int) -> dict:
    sec, nanosec = divmod(int(ns), 1_000_000_000)
    return {"sec": sec, "nanosec": nanosec}


def _xyz(v: np.ndarray) -> dict:
    return {"x": float(v[0]), "y": float(v[1]), "z": float(v[2])}


def _quat(q: np.ndarray) -> dict:
    return {"x": float(q[0]), "y": float(q[1]), "z": float(q[2]), "w": float(q[3])}


class McapWriter:
    """Writes Scans, IMU samples and poses as ROS 2 messages into an MCAP file, atomically."""

    def __init__(self, path: str | Path, compression: str = "zstd", chunk_size: int = 1 << 20):
        if compression not in _COMPRESSION:
            raise McapError(
                f"{path}: compression {compression!r} unknown, expected one of zstd, lz4, none"
            )
        self._tmp, self.path = atomic_target(path)
        self._file = open(self._tmp, "wb")  # noqa: SIM115 - closed in close()/abort()
        self._writer = Ros2Writer(
            self._file, chunk_size=chunk_size, compression=_COMPRESSION[compression]
        )
        self._schemas: dict[str, Schema] = {}

    def _write(self, topic: str, datatype: str, msg: dict, stamp_ns: int) -> None:
        if datatype not in self._schemas:
            self._schemas[datatype] = self._writer.register_msgdef(datatype, MSGDEFS[datatype])
        self._writer.write_message(
            topic, self._schemas[datatype], msg, log_time=int(stamp_ns), publish_time=int(stamp_ns)
        )

    def write_scan(self, scan: Scan, topic: str = "/velodyne_points", frame_id: str | None = None):
        """One PointCloud2 message (x y z intensity [ring] [time]) logged at the scan stamp."""
        self._write(topic, POINTCLOUD2, encode_pointcloud2(scan, frame_id), scan.stamp_ns)

    def write_imu(
        self,
        stamp_ns: np.ndarray,
        gyro: np.ndarray,
        accel: np.ndarray,
        topic: str = "/imu/data",
        frame_id: str = "imu",
        orientation: np.ndarray | None = None,
        cov: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> None:
        """M sensor_msgs/Imu messages; cov = (gyro 3x3, accel 3x3) covariances, else unknown (0)."""
        stamps = np.atleast_1d(np.asarray(stamp_ns, dtype=np.int64))
        gyro, accel = np.atleast_2d(gyro), np.atleast_2d(accel)
        if orientation is not None:
            orientation = np.atleast_2d(orientation)
        gcov = [0.0] * 9 if cov is None else [float(c) for c in np.ravel(cov[0])]
        acov = [0.0] * 9 if cov is None else [float(c) for c in np.ravel(cov[1])]
        for k, s in enumerate(stamps):
            q = orientation[k] if orientation is not None else np.array([0.0, 0.0, 0.0, 1.0])
            msg = {
                "header": {"stamp": _stamp(s), "frame_id": frame_id},
                "orientation": _quat(q),
                # REP-145: covariance[0] = -1 says the device gives no orientation.
                "orientation_covariance": [0.0] * 9
                if orientation is not None
                else [-1.0] + [0.0] * 8,
                "angular_velocity": _xyz(gyro[k]),
                "angular_velocity_covariance": list(gcov),
                "linear_acceleration": _xyz(accel[k]),
                "linear_acceleration_covariance": list(acov),
            }
            self._write(topic, IMU, msg, int(s))

    def write_pose(
        self,
        stamp_ns: np.ndarray | int,
        T: np.ndarray,
        topic: str = "/ground_truth",
        frame_id: str = "world",
        child_frame_id: str = "lidar",
        as_odometry: bool = False,
    ) -> None:
        """K poses (child frame -> world) as PoseStamped, or nav_msgs/Odometry if as_odometry."""
        stamps = np.atleast_1d(np.asarray(stamp_ns, dtype=np.int64))
        T = np.asarray(T, dtype=np.float64).reshape(-1, 4, 4)
        if len(stamps) != len(T):
            raise McapError(f"{self.path}: {len(stamps)} stamps for {len(T)} poses on {topic}")
        for s, Tk in zip(stamps, T, strict=True):
            pose = {"position": _xyz(Tk[:3, 3]), "orientation": _quat(matrix_to_quat(Tk[:3, :3]))}
            header = {"stamp": _stamp(s), "frame_id": frame_id}
            if as_odometry:
                msg = {
                    "header": header,
                    "child_frame_id": child_frame_id,
                    "pose": {"pose": pose, "covariance": [0.0] * 36},
                    "twist": {"twist": {}, "covariance": [0.0] * 36},
                }
                self._write(topic, ODOMETRY, msg, int(s))
            else:
                self._write(topic, POSE_STAMPED, {"header": header, "pose": pose}, int(s))

    def close(self) -> None:
        """Finish the file (summary, footer) and move it into place."""
        if self._file.closed:
            return
        self._writer.finish()
        self._file.close()
        os.replace(self._tmp, self.path)

    def abort(self) -> None:
        """Drop the partial file."""
        if not self._file.closed:
            self._file.close()
        self._tmp.unlink(missing_ok=True)

    def __enter__(self) -> McapWriter:
        return self

    def __exit__(self, exc_type: Any, exc: Any, tb: Any) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()


class _Skips:
    """Messages skipped while reading one topic, by reason, with the first error of each."""

    def __init__(self) -> None:
        self.count: Counter = Counter()
        self.first: dict[str, str] = {}

    def add(self, why: str, error: Exception | None = None) -> None:
        self.count[why] += 1
        if error is not None:
            self.first.setdefault(why, f"{type(error).__name__}: {error}")

    def report(self, path: Path, topic: str, noun: str) -> None:
        for why, n in self.count.items():
            detail = f" (first: {self.first[why]})" if why in self.first else ""
            log.warning("%s: %s: skipped %d %s %s%s", path, topic, n, why, noun, detail)


@dataclass
class TopicSummary:
    """One topic of a log: type, message count, first and last log stamps (ns)."""

    topic: str
    type: str
    count: int
    first_ns: int | None
    last_ns: int | None


def _normalise_type(name: str) -> str:
    """'sensor_msgs/PointCloud2' (ROS 1 style) -> 'sensor_msgs/msg/PointCloud2'."""
    parts = name.split("/")
    return f"{parts[0]}/msg/{parts[1]}" if len(parts) == 2 else name


def _files_of(path_or_paths: str | Path | Iterable[str | Path]) -> tuple[Path, list[Path]]:
    """The log's path and its MCAP files, in recording order."""
    if not isinstance(path_or_paths, (str, Path)):
        files = [Path(p) for p in path_or_paths]
        if not files:
            raise McapError("no MCAP files given")
        return files[0], files
    path = Path(path_or_paths)
    if path.is_file():
        return path, [path]
    if not path.is_dir():
        raise McapError(f"{path}: no such MCAP file or rosbag2 folder")
    files = sorted(path.glob("*.mcap"))
    meta = path / "metadata.yaml"
    if meta.is_file():
        import yaml  # only rosbag2 folders need it

        try:
            info = yaml.safe_load(meta.read_text()).get("rosbag2_bagfile_information", {})
        except (yaml.YAMLError, AttributeError) as e:
            raise McapError(f"{meta}: not a rosbag2 metadata file ({e})") from None
        storage = info.get("storage_identifier", "mcap")
        if storage != "mcap":
            raise McapError(
                f"{meta}: storage {storage!r}, expected 'mcap' (convert with `ros2 bag convert`)"
            )
        listed = [path / p for p in info.get("relative_file_paths") or []]
        present = [p for p in listed if p.is_file()]
        if len(present) < len(listed):
            log.warning(
                "%s: %d of the %d files listed are missing",
                path,
                len(listed) - len(present),
                len(listed),
            )
        files = present or files
    if not files:
        raise McapError(f"{path}: folder holds no .mcap files")
    return path, files


class _File:
    """One MCAP file: its channels, per-channel statistics, and a way to stream its messages."""

    def __init__(self, path: Path):
        self.path = path
        self.truncated = False
        self.decoders = DecoderFactory()  # per file: schema ids are only unique within a file
        try:
            with open(path, "rb") as f:
                head = f.read(len(MAGIC))
        except OSError as e:
            raise McapError(f"{path}: cannot open ({e.strerror})") from None
        if head != MAGIC:
            raise McapError(f"{path}: not an MCAP file (expected magic {MAGIC!r}, found {head!r})")
        # A cut file (no footer) or one written without index is read as a stream.
        self.truncated = not self._has_footer()
        self.streamed = self.truncated
        if not self.streamed:
            try:
                self._index()
            except Exception:  # noqa: BLE001 - a damaged summary: the data may still be read
                self.streamed = True
        if self.streamed:
            self._scan_stream()

    def _has_footer(self) -> bool:
        """Whether the file ends with a Footer record and the magic (a cut file does not)."""
        size = self.path.stat().st_size
        if size < 2 * len(MAGIC) + _FOOTER_SIZE:
            return False
        with open(self.path, "rb") as f:
            f.seek(size - len(MAGIC) - _FOOTER_SIZE)
            tail = f.read()
        return tail[0] == _FOOTER_OPCODE and tail[-len(MAGIC) :] == MAGIC

    def _index(self) -> None:
        with open(self.path, "rb") as f:
            summary = SeekingReader(f).get_summary()
            if summary is None or summary.statistics is None or not summary.chunk_indexes:
                raise _LibMcapError("no summary")
            self.schemas, self.channels = summary.schemas, summary.channels
            self.chunk_indexes = summary.chunk_indexes
            stats = summary.statistics.channel_message_counts
            self.count = {cid: int(stats.get(cid, 0)) for cid in self.channels}
            self.first: dict[int, int] = {}
            self.last: dict[int, int] = {}
            for ci in summary.chunk_indexes:
                for cid, offset in ci.message_index_offsets.items():
                    f.seek(offset)
                    rec = next(StreamReader(f, skip_magic=True).records)
                    times = [t for t, _ in rec.records] if isinstance(rec, MessageIndex) else []
                    lo = min(times, default=ci.message_start_time)
                    hi = max(times, default=ci.message_end_time)
                    self.first[cid] = min(self.first.get(cid, lo), lo)
                    self.last[cid] = max(self.last.get(cid, hi), hi)

    def _scan_stream(self) -> None:
        """A file without summary (cut short): one pass to learn its channels and counts."""
        self.stop_reason: str | None = None
        self.schemas, self.channels = {}, {}
        self.count, self.first, self.last = Counter(), {}, {}
        for _, channel, msg in self._stream():
            cid = channel.id
            self.count[cid] += 1
            self.first[cid] = min(self.first.get(cid, msg.log_time), msg.log_time)
            self.last[cid] = max(self.last.get(cid, msg.log_time), msg.log_time)
        n = sum(self.count.values())
        if self.truncated:
            log.warning(
                "%s: the log is truncated (no summary or footer); read the %d complete "
                "messages before the cut%s",
                self.path,
                n,
                f" ({self.stop_reason})" if self.stop_reason else "",
            )
        elif self.stop_reason:
            log.warning(
                "%s: damaged data after %d messages (%s); read those",
                self.path,
                n,
                self.stop_reason,
            )

    def _stream(self) -> Iterator[tuple[Schema | None, Channel, Message]]:
        """Messages in file order up to the first unreadable record."""
        with open(self.path, "rb") as f:
            reader = NonSeekingReader(f, validate_crcs=True)
            try:
                for schema, channel, msg in reader.iter_messages(log_time_order=False):
                    if schema is not None:
                        self.schemas[schema.id] = schema
                    self.channels[channel.id] = channel
                    yield schema, channel, msg
            except Exception as e:  # noqa: BLE001 - the cut ends a record anywhere (or damage)
                if not isinstance(e, _LibMcapError) or "EndOfFile" not in type(e).__name__:
                    self.stop_reason = f"{type(e).__name__}: {e}"

    def messages(self, topics: set[str]) -> Iterator[tuple[Schema | None, Channel, Message]]:
        """Messages of these topics, in log-time order where the file is indexed."""
        if self.streamed:
            yield from ((s, c, m) for s, c, m in self._stream() if c.topic in topics)
            return
        n = 0
        with open(self.path, "rb") as f:
            try:
                for item in SeekingReader(f, validate_crcs=True).iter_messages(topics=list(topics)):
                    n += 1
                    yield item
            except Exception as e:  # noqa: BLE001 - damaged chunk: zstd, lz4, CRC or record errors
                raise McapError(
                    f"{self.path}: damaged data after {n} messages of {', '.join(topics)} ({e})"
                ) from None

    def unordered_messages(
        self, topics: set[str]
    ) -> Iterator[tuple[Schema | None, Channel, Message]]:
        """Messages of these topics, in no particular order, their chunks decompressed by two
        threads (zstd and the CRC let go of the GIL): for the IMU and ground truth, whose few
        messages share every chunk of the point clouds and are sorted by stamp once read."""
        if self.streamed:
            yield from self.messages(topics)
            return
        ids = {cid for cid, ch in self.channels.items() if ch.topic in topics}
        chunks = [ci for ci in self.chunk_indexes if ids & set(ci.message_index_offsets)]
        fd = os.open(self.path, os.O_RDONLY)

        def load(ci) -> list[Message]:
            # the Chunk record's body: after its opcode (1 byte) and length (8)
            body = os.pread(fd, ci.chunk_length - 9, ci.chunk_start_offset + 9)
            chunk = Chunk.read(ReadDataStream(io.BytesIO(body)))
            records = breakup_chunk(chunk, validate_crc=True)
            return [r for r in records if isinstance(r, Message) and r.channel_id in ids]

        n = 0
        try:
            with ThreadPoolExecutor(max_workers=2, thread_name_prefix="cnnslam-mcap") as pool:
                for messages in pool.map(load, chunks):
                    for msg in messages:
                        channel = self.channels[msg.channel_id]
                        n += 1
                        yield self.schemas.get(channel.schema_id), channel, msg
        except Exception as e:  # noqa: BLE001 - damaged chunk: zstd, lz4, CRC or record errors
            raise McapError(
                f"{self.path}: damaged data after {n} messages of {', '.join(topics)} ({e})"
            ) from None
        finally:
            os.close(fd)

    def decode(self, schema: Schema | None, channel: Channel, msg: Message) -> Any:
        decoder = self.decoders.decoder_for(channel.message_encoding, schema)
        if decoder is None:
            raise McapError(
                f"{self.path}: topic {channel.topic}: cannot decode encoding "
                f"{channel.message_encoding!r}, expected 'cdr' with a ros2msg schema"
            )
        return decoder(msg.data)


class McapReader:
    """Reads an MCAP file, several files, or a rosbag2 MCAP folder as one log."""

    def __init__(
        self,
        path_or_paths: str | Path | Iterable[str | Path],
        lidar_topic: str | None = None,
        imu_topic: str | None = None,
        gt_topic: str | None = None,
    ):
        self.path, paths = _files_of(path_or_paths)
        self._files = [_File(p) for p in paths]
        self.truncated = any(f.truncated for f in self._files)
        self._topics = self._topic_table()
        self.lidar_topic = self._pick(lidar_topic, (POINTCLOUD2,), "lidar", required=True)
        self.imu_topic = self._pick(imu_topic, (IMU,), "imu", required=False)
        self.gt_topic = self._pick(gt_topic, (POSE_STAMPED, ODOMETRY), "gt", required=False)
        self._side: dict[str, list[Any]] | None = None  # see _side_messages

    def _topic_table(self) -> dict[str, TopicSummary]:
        table: dict[str, TopicSummary] = {}
        for f in self._files:
            for cid, ch in f.channels.items():
                schema = f.schemas.get(ch.schema_id)
                name = _normalise_type(schema.name) if schema else "(no schema)"
                t = table.setdefault(ch.topic, TopicSummary(ch.topic, name, 0, None, None))
                t.count += int(f.count.get(cid, 0))
                for attr, pick, src in (("first_ns", min, f.first), ("last_ns", max, f.last)):
                    if cid in src:
                        old = getattr(t, attr)
                        setattr(t, attr, src[cid] if old is None else pick(old, src[cid]))
        return table

    def _pick(
        self, given: str | None, types: tuple[str, ...], kind: str, required: bool
    ) -> str | None:
        listing = ", ".join(f"{t.topic} [{t.type}]" for t in self._topics.values()) or "none"
        if given is not None:
            if given not in self._topics:
                raise McapError(
                    f"{self.path}: --{kind}-topic {given} not in the log; topics: {listing}"
                )
            if self._topics[given].type not in types:
                raise McapError(
                    f"{self.path}: --{kind}-topic {given} is {self._topics[given].type}, "
                    f"expected {' or '.join(types)}"
                )
            return given
        found = [t.topic for t in self._topics.values() if t.type in types]
        if len(found) == 1:
            return found[0]
        if not found and not required:
            return None
        if kind == "gt":
            # Ground truth is optional: a wheel /odom beside it must not stop the mapping.
            log.warning(
                "%s: several %s topics (%s): no ground truth used; choose one with --gt-topic",
                self.path,
                " or ".join(types),
                ", ".join(found),
            )
            return None
        what = "no" if not found else "several"
        raise McapError(
            f"{self.path}: {what} {' or '.join(types)} topics; topics: {listing}; "
            f"choose one with --{kind}-topic"
        )

    @property
    def files(self) -> list[Path]:
        """The MCAP files of the log, in recording order."""
        return [f.path for f in self._files]

    def summary(self) -> list[TopicSummary]:
        """Every topic with its type, message count and first/last stamps, sorted by topic."""
        return [self._topics[k] for k in sorted(self._topics)]

    @property
    def num_scans(self) -> int:
        """LiDAR messages in the log (before empty or repeated scans are dropped)."""
        return self._topics[self.lidar_topic].count

    def __len__(self) -> int:
        return self.num_scans

    def messages(self, topic: str) -> Iterator[tuple[int, Any]]:
        """(log time, decoded message) of one topic over all files, merged in log-time order."""

        def one(k: int, f: _File) -> Iterator[tuple[int, int, int, Callable[[], Any]]]:
            for n, (schema, channel, msg) in enumerate(f.messages({topic})):
                yield msg.log_time, k, n, lambda s=schema, c=channel, m=msg: f.decode(s, c, m)

        # Files of a split log are merged by log time, so overlapping splits stay ordered.
        for t, _, _, decode in heapq.merge(*(one(k, f) for k, f in enumerate(self._files))):
            yield t, decode

    def _unordered(self, topics: set[str]) -> Iterator[tuple[str, Callable[[], Any]]]:
        for f in self._files:
            for schema, channel, msg in f.unordered_messages(topics):
                yield channel.topic, lambda s=schema, c=channel, m=msg, f=f: f.decode(s, c, m)

    def _decoded(self, topic: str, bad: _Skips) -> Iterator[Any]:
        for _, decode in self.messages(topic):
            try:
                yield decode()
            except McapError:
                raise
            except _DECODE_ERRORS as e:
                bad.add("corrupted", e)

    def _side_messages(self, topic: str) -> list[Any]:
        """The decoded messages of the IMU or the ground-truth topic. Both are read in one pass
        (their messages share the chunks of the point clouds, so each pass decompresses the
        whole log: a second of a 600 MB log), and each is kept until it is asked for."""
        if self._side is None or topic not in self._side:
            topics = {t for t in (self.imu_topic, self.gt_topic, topic) if t is not None}
            side: dict[str, list[Any]] = {t: [] for t in topics}
            bad = {t: _Skips() for t in topics}
            for name, decode in self._unordered(topics):
                try:
                    side[name].append(decode())
                except McapError:
                    raise
                except _DECODE_ERRORS as e:
                    bad[name].add("corrupted", e)
            for t in topics:
                bad[t].report(self.path, t, "messages")
            self._side = side
        return self._side.pop(topic)

    def raw_messages(self, topic: str, limit: int | None = None) -> Iterator[Any]:
        """Decoded messages of a topic (for info), skipping ones that do not decode."""
        for n, msg in enumerate(self._decoded(topic, _Skips())):
            if limit is not None and n >= limit:
                return
            yield msg

    def __iter__(self) -> Iterator[Scan]:
        """Scans in header-stamp order; empty, corrupted and repeated scans are skipped."""
        bad = _Skips()
        heap: list[tuple[int, int, Scan]] = []
        last: int | None = None

        def release(scan: Scan) -> Scan | None:
            nonlocal last
            if last is not None and scan.stamp_ns <= last:
                bad.add("repeated" if scan.stamp_ns == last else "out of order")
                return None
            last = scan.stamp_ns
            return scan

        for n, msg in enumerate(self._decoded(self.lidar_topic, bad)):
            try:
                scan = decode_pointcloud2(msg)
            except _DECODE_ERRORS as e:
                bad.add("corrupted", e)
                continue
            if len(scan) == 0:
                bad.add("empty")
                continue
            heapq.heappush(heap, (scan.stamp_ns, n, scan))
            if len(heap) > REORDER_WINDOW and (out := release(heapq.heappop(heap)[2])):
                yield out
        while heap:
            if out := release(heapq.heappop(heap)[2]):
                yield out
        bad.report(self.path, self.lidar_topic, "scans")

    def imu(self) -> ImuSamples | None:
        """All IMU samples of the IMU topic, sorted by stamp, or None when the log has none."""
        if self.imu_topic is None:
            return None
        rows, quats, frame = [], [], "imu"
        for msg in self._side_messages(self.imu_topic):
            w, a, q = msg.angular_velocity, msg.linear_acceleration, msg.orientation
            rows.append((header_stamp_ns(msg), w.x, w.y, w.z, a.x, a.y, a.z))
            has_q = msg.orientation_covariance[0] != -1.0
            quats.append((q.x, q.y, q.z, q.w) if has_q else (np.nan,) * 4)
            frame = msg.header.frame_id or frame
        if not rows:
            return None
        stamps = np.array([r[0] for r in rows], dtype=np.int64)
        order = self._unique_order(stamps, self.imu_topic)
        values = np.array([r[1:] for r in rows], dtype=np.float64)[order]
        q = np.array(quats, dtype=np.float64)[order]
        return ImuSamples(
            stamp_ns=stamps[order],
            gyro=values[:, :3],
            accel=values[:, 3:],
            frame_id=frame,
            orientation=q if np.isfinite(q).all() else None,
        )

    def ground_truth(self) -> GroundTruth | None:
        """Reference poses (child frame -> world) of the GT topic, or None when absent."""
        if self.gt_topic is None:
            return None
        stamps, T = [], []
        for msg in self._side_messages(self.gt_topic):
            pose = msg.pose.pose if hasattr(msg, "child_frame_id") else msg.pose
            p, q = pose.position, pose.orientation
            Tk = np.eye(4)
            Tk[:3, :3] = quat_to_matrix(np.array([q.x, q.y, q.z, q.w]))
            Tk[:3, 3] = (p.x, p.y, p.z)
            stamps.append(header_stamp_ns(msg))
            T.append(Tk)
        if not stamps:
            return None
        s = np.array(stamps, dtype=np.int64)
        order = self._unique_order(s, self.gt_topic)
        return GroundTruth(stamp_ns=s[order], T=np.array(T)[order])

    def _unique_order(self, stamps: np.ndarray, topic: str) -> np.ndarray:
        """Indices that sort the stamps, keeping the first of each repeated stamp."""
        order = np.argsort(stamps, kind="stable")
        keep = np.ones(len(order), dtype=bool)
        keep[1:] = np.diff(stamps[order]) > 0
        if not keep.all():
            log.warning(
                "%s: %s: dropped %d messages with repeated stamps",
                self.path,
                topic,
                int((~keep).sum()),
            )
        return order[keep]
