# The 16-beam starting point's drives (sensor vlp16): pieces of 40 scans of the real KITTI 00-07
# ground truth and random car drives (0-25 m/s, stops, turns, hills), each through its own seeded
# world, half of them with the sensor tilted by up to 4 deg (recipes/cnn_t16/).
#   cnnslam dataset recipes/datasets/beams16_chunks.yaml -o data/enc-16 --encoded 1.0 --rings 16 --half
root: ../../../shared/data/kitti_odometry/poses
defaults:
  sensor: vlp16
  moving_objects: true
  split: train
# Four sets of the blocks below (other pieces of each trajectory, other seeds): about
# 34,000 scans; a few-beam sensor needs many drives, and they are cheap to simulate.
sets:
  - {prefix: a, first_scan: 0, seed: 0}
  - {prefix: b, first_scan: 100, seed: 100000}
  - {prefix: c, first_scan: 50, seed: 200000}
  - {prefix: d, first_scan: 150, seed: 300000}
chunks:
  - {prefix: k00, trajectory: 00.txt, chunk_scans: 40, every_scans: 200, seed: 50000, worlds: [urban, country, highway]}
  - {prefix: k02, trajectory: 02.txt, chunk_scans: 40, every_scans: 200, seed: 50200, worlds: [country, urban, highway]}
  - {prefix: k05, trajectory: 05.txt, chunk_scans: 40, every_scans: 200, seed: 50500, worlds: [urban, country]}
  - {prefix: k07, trajectory: 07.txt, chunk_scans: 40, every_scans: 200, seed: 50700, worlds: [urban, country]}
  - {prefix: t01, trajectory: 01.txt, chunk_scans: 40, every_scans: 200, seed: 51100, worlds: [highway, country], mount_tilt_deg: 4.0}
  - {prefix: t03, trajectory: 03.txt, chunk_scans: 40, every_scans: 200, seed: 51300, worlds: [urban, country], mount_tilt_deg: 4.0}
  - {prefix: t04, trajectory: 04.txt, chunk_scans: 40, every_scans: 200, seed: 51400, worlds: [country, highway], mount_tilt_deg: 4.0}
  - {prefix: t06, trajectory: 06.txt, chunk_scans: 40, every_scans: 200, seed: 51600, worlds: [highway, urban], mount_tilt_deg: 4.0}
  - {prefix: car, seconds: 6.0, count: 40, seed: 52000, worlds: [urban, country, highway]}
  - {prefix: tcar, seconds: 6.0, count: 40, seed: 53000, worlds: [country, highway, urban], mount_tilt_deg: 4.0}
  # Validation (chooses the epoch written): pieces of KITTI 08, as the 64-beam recipe's sim/08
  - {prefix: v08, trajectory: 08.txt, chunk_scans: 40, every_scans: 400, seed: 58000, worlds: [urban, country, highway], split: val}
