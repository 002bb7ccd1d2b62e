# SPDX-License-Identifier: MIT
"""Evaluation: devkit logic on synthetic paths with hand-checkable answers, ATE/RPE, reports."""

from __future__ import annotations

import json
import logging

import numpy as np
import pytest

from cnnslam.errors import TrajectoryError
from cnnslam.evaluation import (
    ate,
    camera_to_lidar_poses,
    evaluate,
    evaluate_many,
    kitti_odometry_error,
    kitti_pooled,
    lidar_to_camera_poses,
    rpe,
    umeyama_alignment,
)
from cnnslam.evaluation.kitti import SEGMENT_LENGTHS_M, last_frames, trajectory_distances
from cnnslam.geometry import make_pose, rot_x, rot_y, rot_z
from cnnslam.io.trajectory import write_kitti_poses

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def line(n: int = 1001, step_m: float = 1.0) -> np.ndarray:
    """Camera-frame straight drive: z forward, step_m a frame."""
    T = np.tile(np.eye(4), (n, 1, 1))
    T[:, 2, 3] = step_m * np.arange(n)
    return T


def wavy(n: int = 600, seed: int = 0) -> np.ndarray:
    """A curving 3-D path with changing heading, 1.17 m a frame.

    1.17 m divides no segment length, so no segment end sits on a rounding tie.
    """
    yaw = np.cumsum(0.02 * np.sin(np.arange(n) / 40.0))
    T = np.tile(np.eye(4), (n, 1, 1))
    for i in range(n):
        T[i, :3, :3] = rot_y(yaw[i]) @ rot_x(0.02 * np.sin(i / 25.0))
    fwd = T[:, :3, 2] * 1.17
    T[1:, :3, 3] = np.cumsum(fwd[:-1], axis=0)
    return T


def valid_segments(n: int):
    """(first, L) pairs of a 1 m/frame line of n poses: last = first + L + 1 must exist."""
    return [(f, L) for f in range(0, n, 10) for L in SEGMENT_LENGTHS_M if f + L + 1 <= n - 1]


# ---- devkit logic -------------------------------------------------------------------------


def test_distances_and_last_frame_follow_the_devkit():
    dist = trajectory_distances(line(11))
    assert np.array_equal(dist, np.arange(11.0))
    # strictly greater: dist[5] == 0 + 5 is not past the end of a 5 m segment, dist[6] is
    assert last_frames(dist, np.array([0, 4, 8]), 5.0).tolist() == [6, 10, -1]


def test_ground_truth_against_itself_scores_zero():
    gt = wavy()
    r = kitti_odometry_error(gt, gt)
    assert r.num_segments > 0
    assert r.t_err_pct == pytest.approx(0.0, abs=1e-9)
    assert r.r_err_deg_100m == pytest.approx(0.0, abs=1e-5)  # acos(1 - eps) ~ 1e-8 rad


def test_scaled_line_gives_one_percent():
    gt = line()
    est = gt.copy()
    est[:, :3, 3] *= 1.01
    r = kitti_odometry_error(gt, est)
    # each segment spans L + 1 m (first frame strictly past L), so its error is 1% (L + 1) / L
    segs = valid_segments(len(gt))
    expected = np.mean([1.0 * (L + 1) / L for _, L in segs])
    assert r.num_segments == len(segs)
    assert r.t_err_pct == pytest.approx(expected, rel=1e-12)
    assert r.t_err_pct == pytest.approx(1.0, abs=0.01)
    assert r.r_err_deg_100m == 0.0
    for L, (t, rr, n) in r.per_length.items():
        assert t == pytest.approx(100.0 * 0.01 * (L + 1) / L, rel=1e-12)
        assert rr == 0.0 and n == sum(1 for _, x in segs if x == L)
    # 1 m a frame at 10 Hz: every segment drives at L / (0.1 (L + 2)) ~ 10 m/s
    assert set(r.per_speed) == {8.0, 10.0}
    assert r.segments[:, 4] == pytest.approx(r.segments[:, 3] / (0.1 * (r.segments[:, 3] + 2)))


def test_constant_yaw_rate_error_gives_known_rotation_error():
    gt = line()
    est = gt.copy()
    w = 1e-4  # rad a frame of heading drift, about the camera's vertical (y) axis
    est[:, :3, :3] = np.stack([rot_y(w * i) for i in range(len(gt))])
    r = kitti_odometry_error(gt, est)
    segs = valid_segments(len(gt))
    # over a segment the estimate turns (L + 1) w too much: r_err = (L + 1) w / L rad/m
    expected = np.mean([(L + 1) * w / L for _, L in segs]) * 180 / np.pi * 100
    assert r.r_err_deg_100m == pytest.approx(expected, rel=1e-8)


def test_pooled_is_the_mean_over_all_segments():
    gt = line()
    a = gt.copy()
    a[:, :3, 3] *= 1.01
    short = line(400)
    b = short.copy()
    b[:, :3, 3] *= 1.03
    ra, rb = kitti_odometry_error(gt, a), kitti_odometry_error(short, b)
    pooled = kitti_pooled([ra, rb])
    n = ra.num_segments + rb.num_segments
    assert pooled.num_segments == n
    want = (ra.t_err_pct * ra.num_segments + rb.t_err_pct * rb.num_segments) / n
    assert pooled.t_err_pct == pytest.approx(want, rel=1e-12)
    assert pooled.t_err_pct != pytest.approx((ra.t_err_pct + rb.t_err_pct) / 2)


def test_short_trajectory_has_no_segments():
    r = kitti_odometry_error(line(50), line(50))
    assert r.num_segments == 0 and np.isnan(r.t_err_pct)
    assert r.to_dict()["t_err_pct"] is None


def test_mismatched_pose_counts_are_rejected():
    with pytest.raises(TrajectoryError, match="estimate has 99 poses, ground truth has 100"):
        kitti_odometry_error(line(100), line(99))
    with pytest.raises(TrajectoryError, match="99 poses"):
        ate(line(100), line(99))


def test_lidar_camera_conversion_round_trips():
    Tr = make_pose(rot_x(-np.pi / 2) @ rot_y(np.pi / 2) @ rot_z(0.01), [0.1, -0.05, -0.27])
    T = wavy(50)
    back = camera_to_lidar_poses(lidar_to_camera_poses(T, Tr[:3]), Tr)
    assert np.allclose(back, T, atol=1e-12)
    assert np.allclose(lidar_to_camera_poses(T, Tr), Tr @ T @ np.linalg.inv(Tr))


# ---- ATE / RPE ----------------------------------------------------------------------------


def test_umeyama_on_hand_data():
    src = np.array([[0.0, 0, 0], [1, 0, 0], [0, 2, 0], [0, 0, 3]])
    R = rot_z(np.pi / 2)
    dst = 2.0 * src @ R.T + [1.0, 2.0, 3.0]
    Rh, th, sh = umeyama_alignment(src, dst, with_scale=True)
    assert np.allclose(Rh, R) and np.allclose(th, [1, 2, 3]) and sh == pytest.approx(2.0)
    Rh, th, sh = umeyama_alignment(src, src @ R.T + [1.0, 0, 0])
    assert np.allclose(Rh, R) and np.allclose(th, [1, 0, 0]) and sh == 1.0


def test_rigidly_moved_trajectory_aligns_to_zero():
    gt = wavy()
    S = make_pose(rot_z(0.7) @ rot_x(0.2), [5.0, -3.0, 2.0])
    res = ate(gt, S @ gt)
    assert res.stats.rmse < 1e-9 and res.stats.max < 1e-9
    assert np.allclose(res.transform, np.linalg.inv(S), atol=1e-9)
    assert ate(gt, S @ gt, align="none").stats.rmse > 1.0


def test_scaled_trajectory_needs_sim3():
    gt = wavy()
    est = make_pose(rot_y(0.3), [1.0, 2.0, 3.0]) @ gt
    est[:, :3, 3] *= 0.5
    assert ate(gt, est, align="se3").stats.rmse > 1.0
    res = ate(gt, est, align="sim3")
    assert res.stats.rmse < 1e-9
    assert res.scale == pytest.approx(2.0, rel=1e-9)


def test_constant_offset_gives_known_ate():
    gt = wavy()
    est = gt.copy()
    est[:, :3, 3] += [0.3, 0.0, 0.4]
    res = ate(gt, est, align="none")
    assert res.stats.rmse == pytest.approx(0.5) and res.stats.std == pytest.approx(0.0, abs=1e-12)
    assert res.stats.median == pytest.approx(0.5) and res.stats.max == pytest.approx(0.5)
    assert ate(gt, est).stats.rmse < 1e-9  # alignment removes a constant offset


def test_ate_statistics_match_evo_definitions():
    gt = line(5)
    est = gt.copy()
    est[:, 0, 3] = [0.0, 1.0, 2.0, 3.0, 4.0]  # errors 0..4 m, sideways
    s = ate(gt, est, align="none").stats
    assert (s.rmse, s.mean, s.median, s.std, s.min, s.max) == pytest.approx(
        (np.sqrt(6.0), 2.0, 2.0, np.sqrt(2.0), 0.0, 4.0)
    )


def test_rpe_per_frame():
    gt = line(101)
    est = gt.copy()
    est[:, 2, 3] *= 1.1  # 0.1 m too far every frame
    r = rpe(gt, est)
    assert r.translation_m.rmse == pytest.approx(0.1) and r.translation_m.std < 1e-9
    assert r.rotation_deg.max == 0.0
    est[:, :3, :3] = np.stack([rot_y(np.radians(0.5) * i) for i in range(len(gt))])
    assert rpe(gt, est).rotation_deg.rmse == pytest.approx(0.5, rel=1e-6)
    # a rigid transform of the whole estimate leaves RPE unchanged
    S = make_pose(rot_z(0.4), [3.0, 1.0, 0.0])
    assert rpe(gt, S @ est).translation_m.rmse == pytest.approx(rpe(gt, est).translation_m.rmse)


# ---- report, JSON, plots ------------------------------------------------------------------


@pytest.fixture
def files(tmp_path):
    gt = wavy(900)
    est = gt.copy()
    est[:, :3, 3] *= 1.02
    write_kitti_poses(tmp_path / "gt.txt", gt)
    write_kitti_poses(tmp_path / "est.txt", est)
    return tmp_path, gt, est


def test_evaluate_json_round_trip_and_summary(files):
    d, gt, est = files
    res = evaluate(d / "est.txt", d / "gt.txt", json_path=d / "out" / "eval.json")
    assert sorted(p.name for p in (d / "out").iterdir()) == ["eval.json"]  # only what was asked
    evaluate(d / "est.txt", d / "gt.txt", md_path=d / "out" / "summary.md")
    data = json.loads((d / "out" / "eval.json").read_text())
    assert data["kitti"]["t_err_pct"] == pytest.approx(res.kitti.t_err_pct, rel=1e-12)
    # positions scaled by 1.02: 2 % of each chord, a little under 2 % of the curved path length
    assert 1.5 < data["kitti"]["t_err_pct"] <= 2.0
    assert data["ate"]["rmse_m"] == pytest.approx(res.ate.stats.rmse)
    assert data["rpe"]["rotation_deg"]["rmse"] == pytest.approx(0.0, abs=1e-6)
    assert data["num_poses"] == 900 and data["metric_frame"] == "camera"
    assert set(data["kitti"]["per_length_m"]) == {f"{L}" for L in range(100, 900, 100)}
    md = (d / "out" / "summary.md").read_text()
    assert "KITTI t_err" in md and "| 100 |" in md
    text = res.format()
    assert "KITTI t_err" in text and "ATE rmse" in text


def test_evaluate_writes_png_plots(files):
    d, _, _ = files
    res = evaluate(d / "est.txt", d / "gt.txt", plots_dir=d / "plots")
    pngs = sorted((d / "plots").glob("*.png"))
    names = {p.name for p in pngs}
    assert {"gt_path.png", "gt_tl.png", "gt_rl.png", "gt_tv.png", "gt_rv.png"} <= names
    for p in pngs:
        assert p.read_bytes()[:8] == PNG_MAGIC
    assert not (d / "plots" / "summary.md").exists()  # plots were asked for, not a summary
    assert not list((d / "plots").glob(".*tmp"))  # atomic writes leave no temporaries
    assert res.files["path_plot"].endswith("gt_path.png")


def test_evaluate_lidar_frame_with_and_without_calib(files, tmp_path):
    d, gt, est = files
    Tr = make_pose(rot_x(-np.pi / 2) @ rot_y(np.pi / 2), [0.0, -0.08, -0.27])
    cam = evaluate(d / "est.txt", d / "gt.txt")
    write_kitti_poses(d / "gt_l.txt", camera_to_lidar_poses(gt, Tr))
    write_kitti_poses(d / "est_l.txt", camera_to_lidar_poses(est, Tr))
    (d / "calib.txt").write_text(
        "P0: 1 0 0 0 0 1 0 0 0 0 1 0\nTr: " + " ".join(f"{v:.15e}" for v in Tr[:3].ravel()) + "\n"
    )
    conv = evaluate(d / "est_l.txt", d / "gt_l.txt", frame="lidar", calib=d / "calib.txt")
    assert conv.metric_frame == "camera" and not conv.note
    assert conv.kitti.t_err_pct == pytest.approx(cam.kitti.t_err_pct, rel=1e-6)
    raw = evaluate(d / "est_l.txt", d / "gt_l.txt", frame="lidar")
    assert raw.metric_frame == "lidar" and "without calibration" in raw.note
    assert "note:" in raw.format()


def test_each_cause_is_said_once(files, caplog):
    d, gt, est = files
    write_kitti_poses(d / "gt_s.txt", gt[:40])  # 46 m: no KITTI segment fits
    write_kitti_poses(d / "est_s.txt", est[:40])
    with caplog.at_level(logging.INFO):
        res = evaluate(d / "est_s.txt", d / "gt_s.txt", frame="lidar", plots_dir=d / "p")
    # Said in the result, which the command prints, and not logged besides.
    assert not [r for r in caplog.records if r.levelno >= logging.WARNING]
    text = res.format()
    assert text.count("without calibration") == 1
    assert text.count("shorter than KITTI's shortest segment (100 m)") == 1
    assert json.loads(json.dumps(res.to_dict()))["notes"] == list(res.notes)


def test_evaluate_many_pools(files):
    d, gt, est = files
    short = gt[:400].copy()
    e2 = short.copy()
    e2[:, :3, 3] *= 1.05
    write_kitti_poses(d / "gt2.txt", short)
    write_kitti_poses(d / "est2.txt", e2)
    pooled = evaluate_many([("a", d / "est.txt", d / "gt.txt"), (d / "est2.txt", d / "gt2.txt")])
    assert list(pooled.sequences) == ["a", "gt2"]
    n = sum(r.kitti.num_segments for r in pooled.sequences.values())
    assert pooled.kitti.num_segments == n
    assert "pooled" in pooled.format()


def test_bad_inputs_raise_trajectory_error(files):
    d, gt, _ = files
    write_kitti_poses(d / "few.txt", gt[:-5])
    with pytest.raises(TrajectoryError, match="895 poses, ground truth has 900"):
        evaluate(d / "few.txt", d / "gt.txt")
    with pytest.raises(TrajectoryError, match="alignment"):
        evaluate(d / "est.txt", d / "gt.txt", align="sim2")
    with pytest.raises(TrajectoryError, match="frame"):
        evaluate(d / "est.txt", d / "gt.txt", frame="imu")


# ---- plots of short and long drives ------------------------------------------------------


def _drift(gt: np.ndarray) -> np.ndarray:
    """An estimate 2 % long with a slow random walk on top."""
    est = gt.copy()
    est[:, :3, 3] *= 1.02
    est[:, :3, 3] += np.cumsum(np.random.default_rng(1).normal(0, 0.02, (len(gt), 3)), axis=0)
    return est


@pytest.mark.parametrize("n", [101, 900])  # 117 m (two KITTI segments) and 1052 m
def test_error_plots_are_curves_for_short_and_long_drives(tmp_path, n):
    from cnnslam.evaluation.plots import error_curves, plot_error_curves

    gt = wavy(n)
    est = _drift(gt)
    k = kitti_odometry_error(gt, est)
    written, notes = plot_error_curves(tmp_path, gt, est, k, "seq")
    assert sorted(p.name for p in written) == [
        "seq_rl.png",
        "seq_rv.png",
        "seq_tl.png",
        "seq_tv.png",
    ]
    for p in written:
        assert p.read_bytes()[:8] == PNG_MAGIC
    curves = error_curves(gt, est, k)
    drive_m = trajectory_distances(gt)[-1]
    assert len(curves.per_length) >= 5 and max(curves.per_length) < drive_m
    if n == 900:  # KITTI's own bins, nothing to explain
        assert list(curves.per_length) == list(SEGMENT_LENGTHS_M) and not notes
    else:  # lengths fitted to the drive, and said so
        assert min(curves.per_length) < 100 and "12-94 m" in notes[0] and curves.fitted
        # the 2 % scale error shows in every fitted bin
        assert all(1.0 < t < 3.0 for t, _, _ in curves.per_length.values())


def test_too_short_for_error_plots_says_so(tmp_path):
    from cnnslam.evaluation.plots import plot_error_curves

    gt = wavy(3)  # two steps: no segment length has three segments
    written, notes = plot_error_curves(tmp_path, gt, gt, kitti_odometry_error(gt, gt), "s")
    assert written == [] and "too few for error plots" in notes[0]
