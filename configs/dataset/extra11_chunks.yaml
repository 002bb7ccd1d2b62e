# More scenes for CNN-t (session 17), for the stage after finetune_t_n2_more_worlds3.yaml:
# each 456 drives through new worlds so far have lowered the six 1000-scan test logs' error, so
# more distinct worlds again. KITTI 00-07 pieces from first_scan 18, through worlds no other set
# drives (seeds 210000-217000), country and urban alike, half of them with a tilted mount.
# 228 drives, 9,120 scans (about 2.5 GB):
#   cnnslam dataset configs/dataset/extra11_chunks.yaml -o data/enc-extra11 --encoded 1.0 [--shard 0/2]
root: ../../../shared/data/kitti_odometry/poses
defaults:
  sensor: hdl64e
  moving_objects: true
  split: train
chunks:
  - {prefix: p00, trajectory: 00.txt, chunk_scans: 40, every_scans: 70, first_scan: 18, seed: 210000, worlds: [country, urban, country, urban], mount_tilt_deg: 4.0}
  - {prefix: p01, trajectory: 01.txt, chunk_scans: 40, every_scans: 70, first_scan: 18, seed: 211000, worlds: [highway, country]}
  - {prefix: p02, trajectory: 02.txt, chunk_scans: 40, every_scans: 70, first_scan: 18, seed: 212000, worlds: [country, urban, highway], mount_tilt_deg: 4.0}
  - {prefix: p03, trajectory: 03.txt, chunk_scans: 40, every_scans: 70, first_scan: 18, seed: 213000, worlds: [urban, country]}
  - {prefix: p04, trajectory: 04.txt, chunk_scans: 40, every_scans: 70, first_scan: 18, seed: 214000, worlds: [country, urban], mount_tilt_deg: 4.0}
  - {prefix: p05, trajectory: 05.txt, chunk_scans: 40, every_scans: 70, first_scan: 18, seed: 215000, worlds: [urban, country, highway]}
  - {prefix: p06, trajectory: 06.txt, chunk_scans: 40, every_scans: 70, first_scan: 18, seed: 216000, worlds: [country, urban, country], mount_tilt_deg: 4.0}
  - {prefix: p07, trajectory: 07.txt, chunk_scans: 40, every_scans: 70, first_scan: 18, seed: 217000, worlds: [country, highway]}
