# SPDX-License-Identifier: MIT
"""The library call behind `cnnslam eval`: score pose files, write JSON, markdown, plots."""

from __future__ import annotations

import json
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from cnnslam.errors import TrajectoryError
from cnnslam.evaluation.kitti import (
    SEGMENT_LENGTHS_M,
    KittiResult,
    kitti_pooled,
    lidar_to_camera_poses,
    result_from_segments,
    sequence_segments,
    trajectory_distances,
)
from cnnslam.evaluation.trajectory_errors import AteResult, RpeResult, ate, rpe
from cnnslam.io.atomic import atomic_write
from cnnslam.io.trajectory import read_kitti_poses

FRAMES = ("camera", "lidar")
NOTE_LIDAR_NO_CALIB = (
    "LiDAR-frame poses scored without calibration Tr: the KITTI metric is computed in the LiDAR "
    "frame, not the camera frame the official benchmark uses"
)


def _fmt(x: float | None, spec: str = ".4f") -> str:
    return "n/a" if x is None or not np.isfinite(x) else format(x, spec)


@dataclass(frozen=True)
class EvalResult:
    """Scores of one estimated trajectory against its ground truth."""

    est_path: str
    gt_path: str
    num_poses: int
    frame: str  # frame of the input files
    metric_frame: str  # frame the errors were computed in
    kitti: KittiResult
    ate: AteResult
    rpe: RpeResult
    notes: tuple[str, ...] = ()  # one for each thing a reader of the figures must know
    files: dict[str, str] = field(default_factory=dict)

    @property
    def note(self) -> str:
        """The notes as one sentence."""
        return "; ".join(self.notes)

    def to_dict(self) -> dict:
        """JSON-ready summary."""
        return {
            "estimate": self.est_path,
            "ground_truth": self.gt_path,
            "num_poses": self.num_poses,
            "input_frame": self.frame,
            "metric_frame": self.metric_frame,
            "notes": list(self.notes),
            "kitti": self.kitti.to_dict(),
            "ate": self.ate.to_dict(),
            "rpe": self.rpe.to_dict(),
        }

    def format(self) -> str:
        """A short human table for the command line."""
        k, a, r = self.kitti, self.ate.stats, self.rpe
        lines = [
            f"poses: {self.num_poses}   metric frame: {self.metric_frame}",
            f"KITTI t_err      {_fmt(k.t_err_pct):>10} %        ({k.num_segments} segments)",
            f"KITTI r_err      {_fmt(k.r_err_deg_100m):>10} deg/100m",
            f"ATE rmse ({self.ate.align:<4}) {_fmt(a.rmse):>10} m        "
            f"mean {_fmt(a.mean)}  max {_fmt(a.max)}",
            f"RPE trans rmse   {_fmt(r.translation_m.rmse):>10} m/frame",
            f"RPE rot rmse     {_fmt(r.rotation_deg.rmse):>10} deg/frame",
        ]
        if self.ate.align == "sim3":
            lines.append(f"Sim(3) scale     {_fmt(self.ate.scale, '.6f'):>10}")
        lines += [f"note: {n}" for n in self.notes]
        return "\n".join(lines)


def _tr(calib: str | Path | np.ndarray | None) -> np.ndarray | None:
    if calib is None or isinstance(calib, np.ndarray):
        return calib
    # Lazy: io.kitti pulls in the scan readers, which evaluating pose files never needs.
    from cnnslam.io.kitti import read_calib

    return read_calib(calib)["Tr"]


def _kitti(gt: np.ndarray, est: np.ndarray) -> tuple[KittiResult, list[str]]:
    """The KITTI metric, and a note instead of the metric's log warning when no segment fits
    (the note reaches the user once, with the figures)."""
    segments = sequence_segments(gt, est)
    if len(segments):
        return result_from_segments(segments), []
    drive_m = float(trajectory_distances(gt)[-1]) if len(gt) > 1 else 0.0
    shortest = min(SEGMENT_LENGTHS_M)
    note = (
        f"the drive ({drive_m:.0f} m) is shorter than KITTI's shortest segment "
        f"({shortest:g} m): no KITTI t_err/r_err"
    )
    nan = float("nan")
    return KittiResult(t_err_pct=nan, r_err_deg_100m=nan, segments=segments), [note]


def score(
    gt: np.ndarray,
    est: np.ndarray,
    frame: str = "camera",
    Tr: np.ndarray | None = None,
    align: str = "se3",
) -> tuple[str, list[str], KittiResult, AteResult, RpeResult]:
    """(metric frame, notes, KITTI, ATE, RPE) of in-memory trajectories. The notes are not
    logged: they travel with the result, and the caller shows them once."""
    if frame not in FRAMES:
        raise TrajectoryError(f"frame {frame!r}: expected one of {', '.join(FRAMES)}")
    metric_frame, notes = frame, []
    if frame == "lidar" and Tr is not None:
        # The devkit scores camera-frame poses; all metrics use that one frame for consistency.
        gt, est = lidar_to_camera_poses(gt, Tr), lidar_to_camera_poses(est, Tr)
        metric_frame = "camera"
    elif frame == "lidar":
        notes.append(NOTE_LIDAR_NO_CALIB)
    kitti, kitti_notes = _kitti(gt, est)
    return metric_frame, notes + kitti_notes, kitti, ate(gt, est, align), rpe(gt, est)


def evaluate(
    est_path: str | Path,
    gt_path: str | Path,
    frame: str = "camera",
    calib: str | Path | np.ndarray | None = None,
    align: str = "se3",
    json_path: str | Path | None = None,
    plots_dir: str | Path | None = None,
    md_path: str | Path | None = None,
) -> EvalResult:
    """Score a KITTI pose file against ground truth; write the JSON (json_path), the markdown
    summary (md_path) and the plots (into plots_dir) that are asked for, and nothing else."""
    est, gt = read_kitti_poses(est_path), read_kitti_poses(gt_path)
    Tr = _tr(calib)
    metric_frame, notes, k, a, r = score(gt, est, frame, Tr, align)
    files: dict[str, str] = {}
    if plots_dir is not None:
        from cnnslam.evaluation import plots  # matplotlib only when plots are asked for

        if metric_frame == "camera" and frame == "lidar":
            gt, est = lidar_to_camera_poses(gt, Tr), lidar_to_camera_poses(est, Tr)
        name = Path(gt_path).stem
        out = Path(plots_dir)
        files["path_plot"] = str(
            plots.plot_trajectory(out / f"{name}_path.png", gt, est, metric_frame, title=name)
        )
        written, plot_notes = plots.plot_error_curves(out, gt, est, k, name)
        files.update({p.stem: str(p) for p in written})
        notes += plot_notes
    res = EvalResult(
        est_path=str(est_path),
        gt_path=str(gt_path),
        num_poses=len(gt),
        frame=frame,
        metric_frame=metric_frame,
        kitti=k,
        ate=a,
        rpe=r,
        notes=tuple(notes),
        files=files,
    )
    if md_path is not None:
        write_markdown(md_path, res)
        res.files["summary_md"] = str(md_path)
    if json_path is not None:
        write_json(json_path, res.to_dict() | {"files": dict(res.files)})
        res.files["json"] = str(json_path)
    return res


def write_json(path: str | Path, data: dict) -> None:
    """Write a summary dict as JSON, atomically; NaN is not JSON, so it must already be None."""
    with atomic_write(path) as f:
        json.dump(data, f, indent=2, allow_nan=False)
        f.write("\n")


def markdown(res: EvalResult) -> str:
    """A markdown summary: headline metrics and the devkit's per-length table."""
    k, a, r = res.kitti, res.ate.stats, res.rpe
    md = [
        f"# Evaluation of `{res.est_path}`",
        "",
        f"Ground truth `{res.gt_path}`, {res.num_poses} poses, metric frame: {res.metric_frame}.",
        "",
        "| metric | value |",
        "|---|---|",
        f"| KITTI t_err (%) | {_fmt(k.t_err_pct)} |",
        f"| KITTI r_err (deg/100 m) | {_fmt(k.r_err_deg_100m)} |",
        f"| KITTI segments | {k.num_segments} |",
        f"| ATE RMSE, {res.ate.align} (m) | {_fmt(a.rmse)} |",
        f"| ATE mean / median / max (m) | {_fmt(a.mean)} / {_fmt(a.median)} / {_fmt(a.max)} |",
        f"| RPE translation RMSE (m/frame) | {_fmt(r.translation_m.rmse)} |",
        f"| RPE rotation RMSE (deg/frame) | {_fmt(r.rotation_deg.rmse)} |",
    ]
    if k.per_length:
        md += ["", "| length (m) | t_err (%) | r_err (deg/100 m) | segments |", "|---|---|---|---|"]
        md += [f"| {L:g} | {t:.4f} | {rr:.4f} | {n} |" for L, (t, rr, n) in k.per_length.items()]
    if res.notes:
        md += ["", *(f"Note: {n}." for n in res.notes)]
    return "\n".join(md) + "\n"


def write_markdown(path: str | Path, res: EvalResult) -> None:
    """Write summary.md atomically."""
    with atomic_write(path) as f:
        f.write(markdown(res))


@dataclass(frozen=True)
class PooledResult:
    """Several sequences: each one's scores and the devkit's pooled KITTI figure."""

    sequences: dict[str, EvalResult]
    kitti: KittiResult

    def to_dict(self) -> dict:
        return {
            "pooled_kitti": self.kitti.to_dict(),
            "sequences": {n: r.to_dict() for n, r in self.sequences.items()},
        }

    def format(self) -> str:
        """Per-sequence KITTI errors and the pooled line."""
        rows = [f"{'sequence':<12} {'t_err %':>10} {'r_err deg/100m':>15} {'ATE m':>10}"]
        for n, r in self.sequences.items():
            rows.append(
                f"{n:<12} {_fmt(r.kitti.t_err_pct):>10} {_fmt(r.kitti.r_err_deg_100m):>15} "
                f"{_fmt(r.ate.stats.rmse):>10}"
            )
        rows.append(
            f"{'pooled':<12} {_fmt(self.kitti.t_err_pct):>10} {_fmt(self.kitti.r_err_deg_100m):>15}"
        )
        rows += [f"note ({n}): {note}" for n, r in self.sequences.items() for note in r.notes]
        return "\n".join(rows)


def evaluate_many(
    pairs: Iterable[tuple[str | Path, str | Path]] | Sequence[tuple[str, str | Path, str | Path]],
    frame: str = "camera",
    calib: str | Path | np.ndarray | None = None,
    align: str = "se3",
    json_path: str | Path | None = None,
) -> PooledResult:
    """Score (est, gt) or (name, est, gt) pairs; pool all KITTI segments as the devkit does."""
    seqs: dict[str, EvalResult] = {}
    for item in pairs:
        name, est, gt = item if len(item) == 3 else (Path(item[1]).stem, *item)
        if name in seqs:
            raise TrajectoryError(f"sequence {name!r} given twice: name the pairs")
        seqs[str(name)] = evaluate(est, gt, frame=frame, calib=calib, align=align)
    pooled = PooledResult(sequences=seqs, kitti=kitti_pooled([r.kitti for r in seqs.values()]))
    if json_path is not None:
        write_json(json_path, pooled.to_dict())
    return pooled
