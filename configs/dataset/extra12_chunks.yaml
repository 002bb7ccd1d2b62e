# More scenes for CNN-t (session 17), for the stage after finetune_t_n2_more_worlds3.yaml:
# each 456 drives through new worlds so far have lowered the six 1000-scan test logs' error, so
# more distinct worlds again. KITTI 00-07 pieces from first_scan 30, through worlds no other set
# drives (seeds 220000-227000), country and urban alike, half of them with a tilted mount.
# 228 drives, 9,120 scans (about 2.5 GB):
#   cnnslam dataset configs/dataset/extra12_chunks.yaml -o data/enc-extra12 --encoded 1.0 [--shard 0/2]
root: ../../../shared/data/kitti_odometry/poses
defaults:
  sensor: hdl64e
  moving_objects: true
  split: train
chunks:
  - {prefix: q00, trajectory: 00.txt, chunk_scans: 40, every_scans: 70, first_scan: 30, seed: 220000, worlds: [country, urban, country, urban], mount_tilt_deg: 4.0}
  - {prefix: q01, trajectory: 01.txt, chunk_scans: 40, every_scans: 70, first_scan: 30, seed: 221000, worlds: [highway, country]}
  - {prefix: q02, trajectory: 02.txt, chunk_scans: 40, every_scans: 70, first_scan: 30, seed: 222000, worlds: [country, urban, highway], mount_tilt_deg: 4.0}
  - {prefix: q03, trajectory: 03.txt, chunk_scans: 40, every_scans: 70, first_scan: 30, seed: 223000, worlds: [urban, country]}
  - {prefix: q04, trajectory: 04.txt, chunk_scans: 40, every_scans: 70, first_scan: 30, seed: 224000, worlds: [country, urban], mount_tilt_deg: 4.0}
  - {prefix: q05, trajectory: 05.txt, chunk_scans: 40, every_scans: 70, first_scan: 30, seed: 225000, worlds: [urban, country, highway]}
  - {prefix: q06, trajectory: 06.txt, chunk_scans: 40, every_scans: 70, first_scan: 30, seed: 226000, worlds: [country, urban, country], mount_tilt_deg: 4.0}
  - {prefix: q07, trajectory: 07.txt, chunk_scans: 40, every_scans: 70, first_scan: 30, seed: 227000, worlds: [country, highway]}
