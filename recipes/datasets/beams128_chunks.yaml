# The 128-beam starting point's drives (sensor os1-128): pieces of 40 scans of the real KITTI 00-07
# ground truth and random car drives (0-25 m/s, stops, turns, hills), each through its own seeded
# world, half of them with the sensor tilted by up to 4 deg (recipes/cnn_t128/).
#   cnnslam dataset recipes/datasets/beams128_chunks.yaml -o data/enc-128 --encoded 1.0 --rings 128 --half
root: ../../../shared/data/kitti_odometry/poses
defaults:
  sensor: os1-128
  moving_objects: true
  split: train
chunks:
  - {prefix: k00, trajectory: 00.txt, chunk_scans: 40, every_scans: 200, seed: 70000, worlds: [urban, country, highway]}
  - {prefix: k02, trajectory: 02.txt, chunk_scans: 40, every_scans: 200, seed: 70200, worlds: [country, urban, highway]}
  - {prefix: k05, trajectory: 05.txt, chunk_scans: 40, every_scans: 200, seed: 70500, worlds: [urban, country]}
  - {prefix: k07, trajectory: 07.txt, chunk_scans: 40, every_scans: 200, seed: 70700, worlds: [urban, country]}
  - {prefix: t01, trajectory: 01.txt, chunk_scans: 40, every_scans: 200, seed: 71100, worlds: [highway, country], mount_tilt_deg: 4.0}
  - {prefix: t03, trajectory: 03.txt, chunk_scans: 40, every_scans: 200, seed: 71300, worlds: [urban, country], mount_tilt_deg: 4.0}
  - {prefix: t04, trajectory: 04.txt, chunk_scans: 40, every_scans: 200, seed: 71400, worlds: [country, highway], mount_tilt_deg: 4.0}
  - {prefix: t06, trajectory: 06.txt, chunk_scans: 40, every_scans: 200, seed: 71600, worlds: [highway, urban], mount_tilt_deg: 4.0}
  - {prefix: car, seconds: 6.0, count: 40, seed: 72000, worlds: [urban, country, highway]}
  - {prefix: tcar, seconds: 6.0, count: 40, seed: 73000, worlds: [country, highway, urban], mount_tilt_deg: 4.0}
  # Validation (chooses the epoch written): pieces of KITTI 08, as the 64-beam recipe's sim/08
  - {prefix: v08, trajectory: 08.txt, chunk_scans: 40, every_scans: 400, seed: 78000, worlds: [urban, country, highway], split: val}
