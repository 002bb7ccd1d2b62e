# Worlds the shipped networks never saw (session 32), for the refining CNN-t trained on the
# first pass's own errors (configs/train/refine_t_n2_first.yaml): in a world it was trained in,
# the first pass errs less, and otherwise, than on a test log. KITTI 00-07 pieces from
# first_scan 55, seeds 410000-417000, country and urban alike, half with a tilted mount.
# 228 drives, 9,120 scans (about 2.5 GB):
#   cnnslam dataset configs/dataset/extra14_chunks.yaml -o data/enc-extra14 --encoded 1.0 [--shard 0/2]
root: ../../../shared/data/kitti_odometry/poses
defaults:
  sensor: hdl64e
  moving_objects: true
  split: train
chunks:
  - {prefix: y00, trajectory: 00.txt, chunk_scans: 40, every_scans: 70, first_scan: 55, seed: 410000, worlds: [country, urban, country, urban], mount_tilt_deg: 4.0}
  - {prefix: y01, trajectory: 01.txt, chunk_scans: 40, every_scans: 70, first_scan: 55, seed: 411000, worlds: [highway, country]}
  - {prefix: y02, trajectory: 02.txt, chunk_scans: 40, every_scans: 70, first_scan: 55, seed: 412000, worlds: [country, urban, highway], mount_tilt_deg: 4.0}
  - {prefix: y03, trajectory: 03.txt, chunk_scans: 40, every_scans: 70, first_scan: 55, seed: 413000, worlds: [urban, country]}
  - {prefix: y04, trajectory: 04.txt, chunk_scans: 40, every_scans: 70, first_scan: 55, seed: 414000, worlds: [country, urban], mount_tilt_deg: 4.0}
  - {prefix: y05, trajectory: 05.txt, chunk_scans: 40, every_scans: 70, first_scan: 55, seed: 415000, worlds: [urban, country, highway]}
  - {prefix: y06, trajectory: 06.txt, chunk_scans: 40, every_scans: 70, first_scan: 55, seed: 416000, worlds: [country, urban, country], mount_tilt_deg: 4.0}
  - {prefix: y07, trajectory: 07.txt, chunk_scans: 40, every_scans: 70, first_scan: 55, seed: 417000, worlds: [country, highway]}
