# SPDX-License-Identifier: MIT
"""Peer odometry on one log (KISS-ICP, small_gicp frame-to-frame GICP), scored when asked.

    .venv/bin/python tools/peers.py LOG [--peer kiss-icp small-gicp] [--gt FILE|log] [--gt-rotation]

The runners live in cnnslam.evaluation.peers (the benchmark uses the same ones); this is their
command line.
"""

from __future__ import annotations

import argparse

from cnnslam.evaluation.peers import DEFAULT_THREADS, PEERS, log_ground_truth, on_true_rotations


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("log", help="MCAP log, rosbag2 folder or KITTI sequence")
    ap.add_argument("--peer", choices=sorted(PEERS), nargs="+", default=sorted(PEERS))
    ap.add_argument("--max-scans", type=int, default=None)
    ap.add_argument("--threads", type=int, default=DEFAULT_THREADS)
    ap.add_argument(
        "--gt", help='KITTI pose file of the ground truth (LiDAR frame) to score, or "log"'
    )
    ap.add_argument(
        "--gt-rotation",
        action="store_true",
        help="also score the translations on the true rotations (the CNN-t protocol)",
    )
    args = ap.parse_args()
    if args.gt_rotation and not args.gt:
        raise SystemExit("--gt-rotation needs --gt")
    gt_all = None
    if args.gt == "log":
        gt_all = log_ground_truth(args.log)
    elif args.gt:
        from cnnslam.io.trajectory import read_kitti_poses

        gt_all = read_kitti_poses(args.gt)
    for name in args.peer:
        run = PEERS[name](args.log, max_scans=args.max_scans, threads=args.threads)
        line = f"{run.name}: {run.scans} scans, {run.seconds:.1f} s, {run.scans_per_s:.1f} scans/s"
        if gt_all is not None:
            from cnnslam.evaluation import ate, kitti_odometry_error

            gt = gt_all[: run.scans]
            k = kitti_odometry_error(gt, run.poses)
            a = ate(gt, run.poses, align="se3")
            line += (
                f"; t_err {k.t_err_pct:.2f} %, r_err {k.r_err_deg_100m:.3f} deg/100m "
                f"({k.num_segments} segments), ATE {a.stats.rmse:.3f} m"
            )
            if args.gt_rotation:
                T, ratio = on_true_rotations(gt, run.poses)
                kt = kitti_odometry_error(gt, T)
                line += f"; on the true rotations t_err {kt.t_err_pct:.2f} %, path {ratio:.4f}"
        print(line)


if __name__ == "__main__":
    main()
