# Validation drives that are neither training nor test data: 43 pieces of 40 scans of the real
# KITTI 00-07 trajectories (every 400th scan) through new worlds (seeds 90000-97000), 1,720 scans.
# For judging a model's scale against the true speed without touching the test logs (session 13:
# the shipped CNN-t's path is 0.997 of the true here; sweeps under 0.3 m read 15 % long, 1.3-2.0 m
# 4 % short, 2-3 m 4 % long).
#   cnnslam dataset configs/dataset/val_chunks.yaml -o data/enc-val --encoded 1.0   # ~4 min
root: ../../../shared/data/kitti_odometry/poses
defaults:
  sensor: hdl64e
  moving_objects: true
  split: val
chunks:
  - {prefix: c00, trajectory: 00.txt, chunk_scans: 40, every_scans: 400, seed: 90000, worlds: [urban, country]}
  - {prefix: c01, trajectory: 01.txt, chunk_scans: 40, every_scans: 400, seed: 91000, worlds: [highway, country]}
  - {prefix: c02, trajectory: 02.txt, chunk_scans: 40, every_scans: 400, seed: 92000, worlds: [country, urban]}
  - {prefix: c03, trajectory: 03.txt, chunk_scans: 40, every_scans: 400, seed: 93000, worlds: [urban, country]}
  - {prefix: c04, trajectory: 04.txt, chunk_scans: 40, every_scans: 400, seed: 94000, worlds: [country, highway]}
  - {prefix: c05, trajectory: 05.txt, chunk_scans: 40, every_scans: 400, seed: 95000, worlds: [urban, country]}
  - {prefix: c06, trajectory: 06.txt, chunk_scans: 40, every_scans: 400, seed: 96000, worlds: [urban, highway]}
  - {prefix: c07, trajectory: 07.txt, chunk_scans: 40, every_scans: 400, seed: 97000, worlds: [country, urban]}
