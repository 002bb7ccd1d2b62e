# More drives for the yaw classifier (paper Sec. III-C): pieces of the real KITTI 00-07
# trajectories, at their speeds, through new worlds. The classifier of yaw_chunks.yaml (mostly
# short, slow random drives) was right on 98 % of the frames of new such drives but on 27 % of
# KITTI 00 pieces (1 m a sweep), where it read the turn 1-2 classes (0.2-0.4 deg) too far left.
# 129 drives, 3870 scans at 0.2 deg (1.4 MB a scan, 5.4 GB):
#   cnnslam dataset configs/dataset/yaw_kitti_chunks.yaml -o data/enc-yaw-kitti --encoded 0.2 [--shard 0/2]
root: ../../../shared/data/kitti_odometry/poses
defaults:
  sensor: hdl64e
  moving_objects: true
  split: train
chunks:
  - {prefix: yk00, trajectory: 00.txt, chunk_scans: 30, every_scans: 130, seed: 70000, worlds: [urban, country, highway]}
  - {prefix: yk01, trajectory: 01.txt, chunk_scans: 30, every_scans: 130, seed: 71000, worlds: [highway, country]}
  - {prefix: yk02, trajectory: 02.txt, chunk_scans: 30, every_scans: 130, seed: 72000, worlds: [country, urban, highway]}
  - {prefix: yk03, trajectory: 03.txt, chunk_scans: 30, every_scans: 130, seed: 73000, worlds: [country, urban]}
  - {prefix: yk04, trajectory: 04.txt, chunk_scans: 30, every_scans: 130, seed: 74000, worlds: [highway, country]}
  - {prefix: yk05, trajectory: 05.txt, chunk_scans: 30, every_scans: 130, seed: 75000, worlds: [urban, country]}
  - {prefix: yk06, trajectory: 06.txt, chunk_scans: 30, every_scans: 130, seed: 76000, worlds: [urban, highway]}
  - {prefix: yk07, trajectory: 07.txt, chunk_scans: 30, every_scans: 130, seed: 77000, worlds: [urban, country], mount_tilt_deg: 4.0}
