# 102 training drives of the yaw classifier (Sec. III-C), at 0.2 deg (64 x 1800, 1.4 MB a scan):
# pieces of KITTI 00, 02, 05, 07 and short random drives, some with the sensor tilted.
#   cnnslam dataset recipes/datasets/yaw_chunks.yaml -o data/enc-yaw --encoded 0.2 [--shard 0/2]
root: ../../../shared/data/kitti_odometry/poses
defaults:
  sensor: hdl64e
  moving_objects: true
  split: train
chunks:
  - {prefix: y00, trajectory: 00.txt, chunk_scans: 30, every_scans: 450, seed: 50000, worlds: [urban, country, highway]}
  - {prefix: y02, trajectory: 02.txt, chunk_scans: 30, every_scans: 450, seed: 52000, worlds: [country, urban, highway]}
  - {prefix: y05, trajectory: 05.txt, chunk_scans: 30, every_scans: 450, seed: 55000, worlds: [urban, country]}
  - {prefix: y07, trajectory: 07.txt, chunk_scans: 30, every_scans: 450, seed: 57000, worlds: [country, urban]}
  - {prefix: ycar, seconds: 4.0, count: 40, seed: 60000, worlds: [urban, country, highway]}
  - {prefix: ytcar, seconds: 4.0, count: 30, seed: 61000, worlds: [country, highway, urban], mount_tilt_deg: 4.0}
