# SPDX-License-Identifier: MIT
"""Known answers of the official KITTI odometry metric on real sequences (shared data)."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from cnnslam.evaluation import evaluate, kitti_odometry_error, kitti_pooled
from cnnslam.io.trajectory import read_kitti_poses

DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "kitti_odometry"

# kitti-odom-eval port of the devkit: (sequence, t_err %, r_err deg/100 m)
KNOWN = [("09", 2.6068429, 0.2877072), ("10", 2.2931741, 0.3693347)]


def _need(*paths: Path) -> None:
    missing = [str(p) for p in paths if not p.is_file()]
    if missing:
        pytest.skip(f"KITTI reference data absent: {', '.join(missing)}")


@pytest.mark.parametrize(("seq", "t_err", "r_err"), KNOWN)
def test_example_result_matches_known_answer(seq, t_err, r_err):
    gt_path, est_path = DATA / "poses" / f"{seq}.txt", DATA / "results" / "example_1" / f"{seq}.txt"
    _need(gt_path, est_path)
    r = kitti_odometry_error(read_kitti_poses(gt_path), read_kitti_poses(est_path))
    print(f"seq {seq}: t_err {r.t_err_pct:.8f} %  r_err {r.r_err_deg_100m:.8f} deg/100m")
    assert r.t_err_pct == pytest.approx(t_err, rel=1e-6)
    assert r.r_err_deg_100m == pytest.approx(r_err, rel=1e-6)


def test_evaluate_files_and_pooled_figure():
    paths = [
        (DATA / "results" / "example_1" / f"{s}.txt", DATA / "poses" / f"{s}.txt")
        for s, _, _ in KNOWN
    ]
    _need(*[p for pair in paths for p in pair])
    results = [evaluate(e, g) for e, g in paths]
    for res, (_, t_err, r_err) in zip(results, KNOWN, strict=True):
        assert res.kitti.t_err_pct == pytest.approx(t_err, rel=1e-6)
        assert res.kitti.r_err_deg_100m == pytest.approx(r_err, rel=1e-6)
    pooled = kitti_pooled([r.kitti for r in results])
    n = [r.kitti.num_segments for r in results]
    want = sum(t * k for (_, t, _), k in zip(KNOWN, n, strict=True)) / sum(n)
    print(f"pooled 09+10: t_err {pooled.t_err_pct:.8f} %  r_err {pooled.r_err_deg_100m:.8f}")
    assert pooled.t_err_pct == pytest.approx(want, rel=1e-6)


def test_ground_truth_against_itself_is_zero_and_fast():
    gt_path = DATA / "poses" / "00.txt"
    _need(gt_path)
    gt = read_kitti_poses(gt_path)
    assert len(gt) == 4541
    t0 = time.perf_counter()
    r = kitti_odometry_error(gt, gt)
    elapsed = time.perf_counter() - t0
    print(
        f"seq 00 vs itself: t_err {r.t_err_pct:.8f} %  r_err {r.r_err_deg_100m:.8f}, "
        f"{r.num_segments} segments in {elapsed:.3f} s"
    )
    assert r.t_err_pct == pytest.approx(0.0, abs=1e-9)
    assert r.r_err_deg_100m == pytest.approx(0.0, abs=1e-5)
    assert elapsed < 2.0
