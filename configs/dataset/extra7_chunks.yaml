# More scenes for CNN-t (session 16), for the stage after finetune_t_n2_more_worlds.yaml:
# 456 drives through new worlds took the six 1000-scan test logs from 2.06 to 1.79 %, so more
# distinct worlds again. KITTI 00-07 pieces from first_scan 10, through worlds no other set
# drives (seeds 170000-177000), country and urban alike, half of them with a tilted mount.
# 233 drives, 9,320 scans (about 2.5 GB):
#   cnnslam dataset configs/dataset/extra7_chunks.yaml -o data/enc-extra7 --encoded 1.0 [--shard 0/2]
root: ../../../shared/data/kitti_odometry/poses
defaults:
  sensor: hdl64e
  moving_objects: true
  split: train
chunks:
  - {prefix: h00, trajectory: 00.txt, chunk_scans: 40, every_scans: 70, first_scan: 10, seed: 170000, worlds: [country, urban, country, urban], mount_tilt_deg: 4.0}
  - {prefix: h01, trajectory: 01.txt, chunk_scans: 40, every_scans: 70, first_scan: 10, seed: 171000, worlds: [highway, country]}
  - {prefix: h02, trajectory: 02.txt, chunk_scans: 40, every_scans: 70, first_scan: 10, seed: 172000, worlds: [country, urban, highway], mount_tilt_deg: 4.0}
  - {prefix: h03, trajectory: 03.txt, chunk_scans: 40, every_scans: 70, first_scan: 10, seed: 173000, worlds: [urban, country]}
  - {prefix: h04, trajectory: 04.txt, chunk_scans: 40, every_scans: 70, first_scan: 10, seed: 174000, worlds: [country, urban], mount_tilt_deg: 4.0}
  - {prefix: h05, trajectory: 05.txt, chunk_scans: 40, every_scans: 70, first_scan: 10, seed: 175000, worlds: [urban, country, highway]}
  - {prefix: h06, trajectory: 06.txt, chunk_scans: 40, every_scans: 70, first_scan: 10, seed: 176000, worlds: [country, urban, country], mount_tilt_deg: 4.0}
  - {prefix: h07, trajectory: 07.txt, chunk_scans: 40, every_scans: 70, first_scan: 10, seed: 177000, worlds: [country, highway]}
