# SPDX-License-Identifier: MIT
"""The `cnnslam` command: parses arguments, builds the config and calls the library."""

from __future__ import annotations

import logging
import os
import sys
from pathlib import Path
from typing import Annotated

# Before numpy loads: OpenBLAS's own threads spin between calls and starve the mapper's reader
# and map threads (end to end 15.2 -> 19.6 scans/s, tools/bench_pipeline.py); torch keeps its
# threads (config model.threads).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import typer  # noqa: E402

app = typer.Typer(
    name="cnnslam",
    help="LiDAR odometry and mapping with the CNN of Velas et al. (2018) and IMU rotation "
    "in a GTSAM pose graph.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)
convert_app = typer.Typer(help="Convert datasets into MCAP logs.", no_args_is_help=True)
app.add_typer(convert_app, name="convert")

LidarTopic = Annotated[str | None, typer.Option(help="PointCloud2 topic (default: the only one).")]
ImuTopic = Annotated[str | None, typer.Option(help="Imu topic (default: the only one).")]
GtTopic = Annotated[str | None, typer.Option(help="Ground-truth topic (PoseStamped/Odometry).")]


class _Progress:
    """A progress(n_done, n_total) callback: a tqdm bar on a terminal, otherwise one plain line
    every 10 % (a bar written to a file or pipe is hundreds of carriage-return updates on one
    line). Nothing is drawn before the first call, so a bar's clock starts with its own work and
    an error before it leaves no empty bar."""

    STEP_PCT = 10
    STEP_WITHOUT_TOTAL = 100  # units between lines when the total is unknown

    def __init__(self, desc: str, unit: str = "scan", stream=None):
        self.desc, self.unit = desc, unit
        self._stream = stream if stream is not None else sys.stderr
        self._tty = self._stream.isatty()
        self._bar = None
        self._finished = False
        self._next = None  # the next count (or percentage) that gets a plain line

    def __call__(self, n_done: int, n_total: int | None = None) -> None:
        if self._tty:
            self._draw(n_done, n_total)
        else:
            self._line(n_done, n_total)

    def _draw(self, n_done: int, n_total: int | None) -> None:
        if self._finished:
            return
        if self._bar is None:
            from tqdm import tqdm

            self._bar = tqdm(
                desc=self.desc,
                unit=self.unit,
                total=n_total,
                initial=n_done,  # the rate from the steps after this one, not from 0 s
                file=self._stream,
                dynamic_ncols=True,
                leave=True,
            )
        if n_total is not None and self._bar.total != n_total:
            self._bar.total = n_total
        self._bar.n = n_done
        self._bar.refresh()
        if n_total is not None and n_done >= n_total:
            # Closed at once: the demo's map bar starts below a finished simulate bar.
            self._bar.close()
            self._finished = True

    def _line(self, n_done: int, n_total: int | None) -> None:
        if n_total:
            pct = 100.0 * n_done / n_total
            if self._next is None or pct >= self._next or n_done >= n_total:
                self._next = (int(pct) // self.STEP_PCT + 1) * self.STEP_PCT
                self._print(f"{self.desc}: {n_done}/{n_total} {self.unit}s ({pct:.0f} %)")
        elif self._next is None or n_done >= self._next:
            self._next = (n_done // self.STEP_WITHOUT_TOTAL + 1) * self.STEP_WITHOUT_TOTAL
            self._print(f"{self.desc}: {n_done} {self.unit}s")

    def _print(self, line: str) -> None:
        self._stream.write(line + "\n")
        self._stream.flush()

    def close(self) -> None:
        if self._bar is not None and not self._finished:
            self._bar.close()
            self._finished = True


def _progress(desc: str, unit: str = "scan") -> _Progress:
    return _Progress(desc, unit)


def _check_folder_output(path: Path) -> None:
    """OUTPUT is a folder to write into: it, and every part of its path that exists, must be
    a folder (a file there would end in a FileExistsError deep inside the job)."""
    from cnnslam.errors import InputError

    for p in (path, *path.parents):
        if p.exists():
            if not p.is_dir():
                what = "is a file" if p == path else f"has a file on its path ({p})"
                raise InputError(f"{path}: expected a results folder, but it {what}")
            return


def _check_file_output(path: Path) -> None:
    """OUTPUT is a file to write: not a folder, and every part of its path that exists a
    folder."""
    from cnnslam.errors import InputError

    if path.is_dir():
        raise InputError(f"{path}: expected a file to write, found a folder")
    for p in path.parents:
        if p.exists():
            if not p.is_dir():
                raise InputError(f"{path}: expected a file in a folder, but {p} is a file")
            return


@app.command()
def info(
    log: Annotated[
        Path, typer.Argument(help="MCAP file, rosbag2 folder, KITTI sequence or checkpoint (.pt).")
    ],
    lidar_topic: LidarTopic = None,
    imu_topic: ImuTopic = None,
    gt_topic: GtTopic = None,
) -> None:
    """Print topics, message counts, duration, rates, fields and points per scan of a log, or
    what a model checkpoint (.pt) holds and what it was trained or adapted on."""
    from cnnslam.io.info import format_info, log_info

    if log.suffix == ".pt":
        from cnnslam.nn.checkpoint import describe

        typer.echo(describe(log))
        return
    typer.echo(
        format_info(log_info(log, lidar_topic=lidar_topic, imu_topic=imu_topic, gt_topic=gt_topic))
    )


@app.command()
def simulate(
    output: Annotated[Path, typer.Option("-o", "--output", help="MCAP log to write.")],
    world: Annotated[
        str,
        typer.Option(
            help="urban | highway | country | tunnel (smooth, straight) | blocks (alike, repeated)"
        ),
    ] = "urban",
    sensor: Annotated[
        str, typer.Option(help="hdl64e | vlp16 | vlp32c | os1-64 | os1-128")
    ] = "hdl64e",
    imu: Annotated[
        str, typer.Option(help="IMU grade: oxts-rt3003 | mems | perfect")
    ] = "oxts-rt3003",
    seconds: Annotated[float | None, typer.Option(help="Length of a random drive.")] = None,
    trajectory: Annotated[
        Path | None, typer.Option(help="KITTI poses file to drive along (camera frame).")
    ] = None,
    max_scans: Annotated[int | None, typer.Option(help="Stop after this many scans.")] = None,
    moving_objects: Annotated[bool, typer.Option(help="Other cars on the road.")] = True,
    convoy: Annotated[
        int, typer.Option(help="More cars that keep pace with the sensor (ahead, behind, beside).")
    ] = 0,
    drop_every: Annotated[
        int, typer.Option(help="Every n-th sweep missing from the log (0: none).")
    ] = 0,
    mount_height: Annotated[
        float | None,
        typer.Option(help="Sensor height above the road in m (default: 1.73, the KITTI car's)."),
    ] = None,
    seed: Annotated[int, typer.Option(help="Random seed: same seed, same bytes.")] = 0,
) -> None:
    """Write a simulated LiDAR + IMU log with ground truth (LOG.gt_kitti.txt beside it)."""
    from cnnslam.simulation import simulate_log

    _check_file_output(output)
    if seconds is None and trajectory is None:
        seconds = 10.0
    bar = _progress("simulate")
    try:
        summary = simulate_log(
            output,
            world=world,
            sensor=sensor,
            imu_grade=imu,
            seconds=seconds,
            trajectory=trajectory,
            seed=seed,
            moving_objects=moving_objects,
            max_scans=max_scans,
            convoy=convoy,
            drop_every=drop_every,
            mount_height_m=mount_height,
            progress=bar,
        )
    finally:
        bar.close()
    typer.echo(f"wrote {output} ({summary.get('scans', '?')} scans) and its ground truth")


@app.command()
def dataset(
    config: Annotated[Path, typer.Argument(help="Dataset YAML (see configs/dataset/).")],
    output: Annotated[Path, typer.Option("-o", "--output", help="Folder of NN.mcap logs.")],
    encoded: Annotated[
        float | None,
        typer.Option(
            help="Write training matrices at this resolution R (deg, e.g. 1.0) instead of logs."
        ),
    ] = None,
    rings: Annotated[int, typer.Option(help="Rows of the --encoded matrices.")] = 64,
    half: Annotated[
        bool, typer.Option(help="Store the --encoded matrices as float16 (half the disk).")
    ] = False,
    shard: Annotated[
        str, typer.Option(help="I/N: build every N-th sequence from the I-th (parallel runs).")
    ] = "0/1",
) -> None:
    """Write a KITTI-like suite of simulated sequences (resumable)."""
    from cnnslam.errors import ConfigError
    from cnnslam.lidar.encoding import Encoder
    from cnnslam.simulation.dataset import build_dataset

    try:
        i, n = (int(v) for v in shard.split("/"))
        if not 0 <= i < n:
            raise ValueError
    except ValueError:
        raise ConfigError(f"--shard must be I/N with 0 <= I < N, got {shard!r}") from None
    if half and encoded is None:
        raise ConfigError("--half stores --encoded matrices; give --encoded R as well")
    enc = None
    if encoded is not None:
        try:
            enc = Encoder(rings, encoded)
        except ValueError as e:
            raise ConfigError(f"--encoded/--rings: {e}") from None
    _check_folder_output(output)
    bar = _progress("dataset", unit="seq")
    try:
        build_dataset(config, output, progress=bar, encoder=enc, shard=(i, n), half=half)
    finally:
        bar.close()
    typer.echo(f"dataset written to {output}")


@convert_app.command("kitti")
def convert_kitti(
    seq_dir: Annotated[Path, typer.Argument(help="KITTI odometry sequence or raw drive folder.")],
    output: Annotated[Path, typer.Option("-o", "--output", help="MCAP log to write.")],
    poses: Annotated[Path | None, typer.Option(help="Ground-truth poses file.")] = None,
) -> None:
    """Convert a KITTI sequence into an MCAP log (PointCloud2 with ring, Imu, ground truth)."""
    from cnnslam.io.convert import convert_kitti as run_convert

    _check_file_output(output)
    bar = _progress("convert")
    try:
        run_convert(seq_dir, output, poses_path=poses, progress=bar)
    finally:
        bar.close()
    typer.echo(f"wrote {output}")


@app.command()
def train(
    config: Annotated[
        Path, typer.Argument(help="Training YAML (recipes/, or configs/train/quick.yaml).")
    ],
) -> None:
    """Train a network (also under torchrun for several processes)."""
    from cnnslam.training import train as run_train

    summary = run_train(config)
    if summary.get("rank", 0) == 0:
        last = summary["history"][-1] if summary["history"] else {}
        typer.echo(
            f"trained {summary['epochs']} epochs on {summary['train_samples']} samples; "
            f"last epoch: {last}"
        )
        typer.echo(
            f"checkpoints: {summary['last']} (last), {summary['best']} (best); "
            f"losses: {summary['csv']}"
        )


@app.command("map")
def map_(
    log: Annotated[Path, typer.Argument(help="MCAP file, rosbag2 folder or KITTI sequence.")],
    output: Annotated[Path, typer.Option("-o", "--output", help="Results folder.")],
    config: Annotated[Path | None, typer.Option(help="YAML overriding the defaults.")] = None,
    model: Annotated[Path | None, typer.Option(help="Translation model checkpoint.")] = None,
    lidar_topic: LidarTopic = None,
    imu_topic: ImuTopic = None,
    gt_topic: GtTopic = None,
    max_scans: Annotated[int | None, typer.Option(help="Stop after this many scans.")] = None,
) -> None:
    """Estimate the trajectory of a log and write the registered map and poses into OUTPUT."""
    from cnnslam.config import load_config
    from cnnslam.pipeline import Mapper

    overrides: dict = {"input": {}, "model": {}}
    for key, value in (
        ("lidar_topic", lidar_topic),
        ("imu_topic", imu_topic),
        ("gt_topic", gt_topic),
        ("max_scans", max_scans),
    ):
        if value is not None:
            overrides["input"][key] = value
    if model is not None:
        overrides["model"]["checkpoint"] = str(model)
    _check_folder_output(output)
    cfg = load_config(config, overrides)
    bar = _progress("map")
    try:
        summary = Mapper(cfg, log, output, progress=bar).run()
    finally:
        bar.close()
    typer.echo(summary.format())


@app.command()
def adapt(
    logs: Annotated[
        list[Path],
        typer.Argument(
            help="The sensor's own logs (MCAP, rosbag2, KITTI); no ground truth needed."
        ),
    ],
    output: Annotated[Path, typer.Option("-o", "--output", help="Adapted CNN-t checkpoint (.pt).")],
    minutes: Annotated[
        float, typer.Option(help="Training time budget (CNN-t and its refiner), in minutes.")
    ] = 10.0,
    config: Annotated[
        Path | None, typer.Option(help="YAML the logs are mapped with (topics, sensor...).")
    ] = None,
    from_: Annotated[
        list[Path] | None,
        typer.Option(
            "--from", help="A results folder of `cnnslam map` per log, reused instead of mapping."
        ),
    ] = None,
    work: Annotated[
        Path | None,
        typer.Option(
            help="Work folder (maps, encodings, training); default OUTPUT.work beside it."
        ),
    ] = None,
    holdout: Annotated[
        float, typer.Option(help="Share of each log (its end) held out to measure the gain.")
    ] = 0.2,
    refiner: Annotated[
        bool,
        typer.Option(
            help="Also adapt the refining CNN-t (on the simulated OS1-64 shift it halved one "
            "test drive's error and doubled the other's)."
        ),
    ] = False,
) -> None:
    """Fine-tune the CNN-t on your own logs: each is mapped with the registration-refined
    odometry, whose poses are the labels. Run the same command again to resume."""
    from cnnslam.config import load_config
    from cnnslam.training.adapt import adapt as run_adapt

    _check_file_output(output)
    result = run_adapt(
        logs,
        output,
        minutes=minutes,
        map_config=load_config(config),
        from_dirs=from_,
        work_dir=work,
        holdout=holdout,
        refiner=refiner,
        progress=_progress,
    )
    typer.echo(result.format())
    typer.echo(f"use it with: cnnslam map LOG -o OUT/ --model {output}")


@app.command("eval")
def eval_(
    est: Annotated[Path, typer.Argument(help="Estimated poses (KITTI format).")],
    gt: Annotated[Path, typer.Argument(help="Ground-truth poses (KITTI format).")],
    json: Annotated[Path | None, typer.Option("--json", help="Write the figures as JSON.")] = None,
    markdown: Annotated[
        Path | None, typer.Option("--markdown", help="Write the figures as a markdown table.")
    ] = None,
    plots: Annotated[Path | None, typer.Option(help="Folder for PNG plots.")] = None,
    frame: Annotated[
        str, typer.Option(help="camera (KITTI files) | lidar (cnnslam/simulator)")
    ] = "camera",
    calib: Annotated[
        Path | None, typer.Option(help="KITTI calib.txt: LiDAR poses -> camera.")
    ] = None,
    align: Annotated[str, typer.Option(help="ATE alignment: se3 | sim3 | none")] = "se3",
) -> None:
    """Score a trajectory: official KITTI t_err/r_err, ATE and RPE."""
    from cnnslam.evaluation import evaluate

    if plots is not None:
        _check_folder_output(plots)
    for path in (json, markdown):
        if path is not None:
            _check_file_output(path)
    result = evaluate(
        est,
        gt,
        frame=frame,
        calib=calib,
        align=align,
        json_path=json,
        plots_dir=plots,
        md_path=markdown,
    )
    typer.echo(result.format())


@app.command()
def demo(
    output: Annotated[Path, typer.Option("-o", "--output", help="Results folder.")] = Path(
        "results/demo"
    ),
    seconds: Annotated[float, typer.Option(help="Length of the simulated drive.")] = 12.0,
) -> None:
    """The main job on the embedded default: simulate a short log, map it with the shipped model.

    The log is simulated again only when --seconds (or another demo setting) differs from the
    one the log in OUTPUT was made with; otherwise it is reused."""
    from cnnslam.demo import run_demo

    _check_folder_output(output)
    # One bar each: the map bar's clock must not include the simulation.
    simulate_bar, map_bar = _progress("simulate"), _progress("map")
    try:
        summary = run_demo(
            output, seconds=seconds, simulate_progress=simulate_bar, map_progress=map_bar
        )
    finally:
        simulate_bar.close()
        map_bar.close()
    typer.echo(summary.format())


@app.command()
def view(
    results: Annotated[Path, typer.Argument(help="Results folder of `cnnslam map`.")],
) -> None:
    """Show the map (map.ply) and the trajectory (poses_kitti.txt) in Open3D's viewer."""
    from cnnslam.visualization import show_results

    show_results(results)


@app.command("dump-config")
def dump_config() -> None:
    """Print every default setting as YAML (copy it, edit it, pass it with --config)."""
    from cnnslam.config import Config
    from cnnslam.config import dump_config as dump

    typer.echo(dump(Config()), nl=False)


def main() -> None:
    """Console entry point: the one place where the package's errors become a message and exit 1."""
    from cnnslam.errors import CnnSlamError
    from cnnslam.runtime import reuse_large_blocks

    logging.basicConfig(level=logging.INFO, format="%(levelname)s: %(message)s")
    logging.getLogger("numexpr").setLevel(logging.WARNING)
    reuse_large_blocks()  # the one allocator policy of the process
    try:
        app(standalone_mode=False)
    except CnnSlamError as e:
        typer.echo(f"cnnslam: error: {e}", err=True)
        sys.exit(1)
    except KeyboardInterrupt:
        typer.echo("cnnslam: interrupted", err=True)
        sys.exit(130)
    except typer.Exit as e:
        sys.exit(e.exit_code)
    except typer.Abort:
        typer.echo("cnnslam: aborted", err=True)
        sys.exit(1)
    except Exception as e:
        # Usage errors of the (vendored) click inside typer: shown as click shows them.
        if hasattr(e, "show") and hasattr(e, "exit_code"):
            e.show()
            sys.exit(e.exit_code)
        raise


if __name__ == "__main__":
    main()
