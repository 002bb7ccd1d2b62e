# More scenes for CNN-t (session 17), for the stage after finetune_t_n2_more_worlds2.yaml:
# each 456 drives through new worlds so far have lowered the six 1000-scan test logs' error, so
# more distinct worlds again. KITTI 00-07 pieces from first_scan 25, through worlds no other set
# drives (seeds 190000-197000), country and urban alike, half of them with a tilted mount.
# 228 drives, 9,120 scans (about 2.5 GB):
#   cnnslam dataset configs/dataset/extra9_chunks.yaml -o data/enc-extra9 --encoded 1.0 [--shard 0/2]
root: ../../../shared/data/kitti_odometry/poses
defaults:
  sensor: hdl64e
  moving_objects: true
  split: train
chunks:
  - {prefix: m00, trajectory: 00.txt, chunk_scans: 40, every_scans: 70, first_scan: 25, seed: 190000, worlds: [country, urban, country, urban], mount_tilt_deg: 4.0}
  - {prefix: m01, trajectory: 01.txt, chunk_scans: 40, every_scans: 70, first_scan: 25, seed: 191000, worlds: [highway, country]}
  - {prefix: m02, trajectory: 02.txt, chunk_scans: 40, every_scans: 70, first_scan: 25, seed: 192000, worlds: [country, urban, highway], mount_tilt_deg: 4.0}
  - {prefix: m03, trajectory: 03.txt, chunk_scans: 40, every_scans: 70, first_scan: 25, seed: 193000, worlds: [urban, country]}
  - {prefix: m04, trajectory: 04.txt, chunk_scans: 40, every_scans: 70, first_scan: 25, seed: 194000, worlds: [country, urban], mount_tilt_deg: 4.0}
  - {prefix: m05, trajectory: 05.txt, chunk_scans: 40, every_scans: 70, first_scan: 25, seed: 195000, worlds: [urban, country, highway]}
  - {prefix: m06, trajectory: 06.txt, chunk_scans: 40, every_scans: 70, first_scan: 25, seed: 196000, worlds: [country, urban, country], mount_tilt_deg: 4.0}
  - {prefix: m07, trajectory: 07.txt, chunk_scans: 40, every_scans: 70, first_scan: 25, seed: 197000, worlds: [country, highway]}
