# 99 pieces of the KITTI trajectories that hold most of their sweeps above 1.4 m (01, 04, 06),
# through new worlds.
#   cnnslam dataset recipes/datasets/fast_chunks.yaml -o data/enc-fast --encoded 1.0 [--shard 0/2]
root: ../../../shared/data/kitti_odometry/poses
defaults:
  sensor: hdl64e
  moving_objects: true
  split: train
chunks:
  - {prefix: f01, trajectory: 01.txt, chunk_scans: 40, every_scans: 25, seed: 100000, worlds: [highway, country, urban, highway]}
  - {prefix: g01, trajectory: 01.txt, chunk_scans: 40, every_scans: 50, seed: 101000, worlds: [country, highway], mount_tilt_deg: 4.0}
  - {prefix: f04, trajectory: 04.txt, chunk_scans: 40, every_scans: 20, seed: 104000, worlds: [highway, urban, country], mount_tilt_deg: 4.0}
  - {prefix: f06, trajectory: 06.txt, chunk_scans: 40, every_scans: 50, seed: 106000, worlds: [urban, highway, country]}
