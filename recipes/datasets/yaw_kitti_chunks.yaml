# Pieces of the real KITTI 00-07 trajectories at their speeds through new worlds, for the yaw
# classifier: 128 drives, 3,840 scans at 0.2 deg (5.4 GB).
#   cnnslam dataset recipes/datasets/yaw_kitti_chunks.yaml -o data/enc-yaw-kitti --encoded 0.2 [--shard 0/2]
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
