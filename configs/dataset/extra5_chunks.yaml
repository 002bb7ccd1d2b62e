# More scenes for CNN-t (session 16): the 234 new worlds of extra4 moved the held-out logs
# most in session 15, so more distinct worlds again. The pieces of KITTI 00-07 between those of
# extra3/extra4 (first_scan 35), through 228 worlds no other set drives (seeds
# 150000-157000), country and urban alike, half of them with a tilted mount. 9,120 scans
# (2.4 GB):
#   cnnslam dataset configs/dataset/extra5_chunks.yaml -o data/enc-extra5 --encoded 1.0 [--shard 0/2]
root: ../../../shared/data/kitti_odometry/poses
defaults:
  sensor: hdl64e
  moving_objects: true
  split: train
chunks:
  - {prefix: f00, trajectory: 00.txt, chunk_scans: 40, every_scans: 70, first_scan: 35, seed: 150000, worlds: [urban, country, highway, country]}
  - {prefix: f01, trajectory: 01.txt, chunk_scans: 40, every_scans: 70, first_scan: 35, seed: 151000, worlds: [country, highway], mount_tilt_deg: 4.0}
  - {prefix: f02, trajectory: 02.txt, chunk_scans: 40, every_scans: 70, first_scan: 35, seed: 152000, worlds: [urban, country, urban]}
  - {prefix: f03, trajectory: 03.txt, chunk_scans: 40, every_scans: 70, first_scan: 35, seed: 153000, worlds: [country, urban], mount_tilt_deg: 4.0}
  - {prefix: f04, trajectory: 04.txt, chunk_scans: 40, every_scans: 70, first_scan: 35, seed: 154000, worlds: [highway, country]}
  - {prefix: f05, trajectory: 05.txt, chunk_scans: 40, every_scans: 70, first_scan: 35, seed: 155000, worlds: [country, urban, country], mount_tilt_deg: 4.0}
  - {prefix: f06, trajectory: 06.txt, chunk_scans: 40, every_scans: 70, first_scan: 35, seed: 156000, worlds: [urban, highway, country]}
  - {prefix: f07, trajectory: 07.txt, chunk_scans: 40, every_scans: 70, first_scan: 35, seed: 157000, worlds: [urban, country], mount_tilt_deg: 4.0}
