# Worlds the shipped networks never saw (session 32), for the refining CNN-t trained on the
# first pass's own errors (configs/train/refine_t_n2_first.yaml): in a world it was trained in,
# the first pass errs less, and otherwise, than on a test log. KITTI 00-07 pieces from
# first_scan 15, seeds 400000-407000, country and urban alike, half with a tilted mount.
# 228 drives, 9,120 scans (about 2.5 GB):
#   cnnslam dataset configs/dataset/extra13_chunks.yaml -o data/enc-extra13 --encoded 1.0 [--shard 0/2]
root: ../../../shared/data/kitti_odometry/poses
defaults:
  sensor: hdl64e
  moving_objects: true
  split: train
chunks:
  - {prefix: x00, trajectory: 00.txt, chunk_scans: 40, every_scans: 70, first_scan: 15, seed: 400000, worlds: [country, urban, country, urban], mount_tilt_deg: 4.0}
  - {prefix: x01, trajectory: 01.txt, chunk_scans: 40, every_scans: 70, first_scan: 15, seed: 401000, worlds: [highway, country]}
  - {prefix: x02, trajectory: 02.txt, chunk_scans: 40, every_scans: 70, first_scan: 15, seed: 402000, worlds: [country, urban, highway], mount_tilt_deg: 4.0}
  - {prefix: x03, trajectory: 03.txt, chunk_scans: 40, every_scans: 70, first_scan: 15, seed: 403000, worlds: [urban, country]}
  - {prefix: x04, trajectory: 04.txt, chunk_scans: 40, every_scans: 70, first_scan: 15, seed: 404000, worlds: [country, urban], mount_tilt_deg: 4.0}
  - {prefix: x05, trajectory: 05.txt, chunk_scans: 40, every_scans: 70, first_scan: 15, seed: 405000, worlds: [urban, country, highway]}
  - {prefix: x06, trajectory: 06.txt, chunk_scans: 40, every_scans: 70, first_scan: 15, seed: 406000, worlds: [country, urban, country], mount_tilt_deg: 4.0}
  - {prefix: x07, trajectory: 07.txt, chunk_scans: 40, every_scans: 70, first_scan: 15, seed: 407000, worlds: [country, highway]}
