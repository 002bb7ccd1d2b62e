# More scenes for CNN-t (session 16): the 234 new worlds of extra4 moved the held-out logs
# most in session 15, so more distinct worlds again. The pieces of KITTI 00-07 between those of
# extra3/extra4 (first_scan 52), through 228 worlds no other set drives (seeds
# 160000-167000), country and urban alike, half of them with a tilted mount. 9,120 scans
# (2.4 GB):
#   cnnslam dataset configs/dataset/extra6_chunks.yaml -o data/enc-extra6 --encoded 1.0 [--shard 0/2]
root: ../../../shared/data/kitti_odometry/poses
defaults:
  sensor: hdl64e
  moving_objects: true
  split: train
chunks:
  - {prefix: g00, trajectory: 00.txt, chunk_scans: 40, every_scans: 70, first_scan: 52, seed: 160000, worlds: [country, urban, country, urban], mount_tilt_deg: 4.0}
  - {prefix: g01, trajectory: 01.txt, chunk_scans: 40, every_scans: 70, first_scan: 52, seed: 161000, worlds: [highway, country]}
  - {prefix: g02, trajectory: 02.txt, chunk_scans: 40, every_scans: 70, first_scan: 52, seed: 162000, worlds: [country, urban, highway], mount_tilt_deg: 4.0}
  - {prefix: g03, trajectory: 03.txt, chunk_scans: 40, every_scans: 70, first_scan: 52, seed: 163000, worlds: [urban, country]}
  - {prefix: g04, trajectory: 04.txt, chunk_scans: 40, every_scans: 70, first_scan: 52, seed: 164000, worlds: [country, urban], mount_tilt_deg: 4.0}
  - {prefix: g05, trajectory: 05.txt, chunk_scans: 40, every_scans: 70, first_scan: 52, seed: 165000, worlds: [urban, country, highway]}
  - {prefix: g06, trajectory: 06.txt, chunk_scans: 40, every_scans: 70, first_scan: 52, seed: 166000, worlds: [country, urban, country], mount_tilt_deg: 4.0}
  - {prefix: g07, trajectory: 07.txt, chunk_scans: 40, every_scans: 70, first_scan: 52, seed: 167000, worlds: [country, highway]}
