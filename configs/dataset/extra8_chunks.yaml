# More scenes for CNN-t (session 16), for the stage after finetune_t_n2_more_worlds.yaml:
# 456 drives through new worlds took the six 1000-scan test logs from 2.06 to 1.79 %, so more
# distinct worlds again. KITTI 00-07 pieces from first_scan 60, through worlds no other set
# drives (seeds 180000-187000), country and urban alike, half of them with a tilted mount.
# 228 drives, 9,120 scans (about 2.5 GB):
#   cnnslam dataset configs/dataset/extra8_chunks.yaml -o data/enc-extra8 --encoded 1.0 [--shard 0/2]
root: ../../../shared/data/kitti_odometry/poses
defaults:
  sensor: hdl64e
  moving_objects: true
  split: train
chunks:
  - {prefix: j00, trajectory: 00.txt, chunk_scans: 40, every_scans: 70, first_scan: 60, seed: 180000, worlds: [country, urban, country, urban], mount_tilt_deg: 4.0}
  - {prefix: j01, trajectory: 01.txt, chunk_scans: 40, every_scans: 70, first_scan: 60, seed: 181000, worlds: [highway, country]}
  - {prefix: j02, trajectory: 02.txt, chunk_scans: 40, every_scans: 70, first_scan: 60, seed: 182000, worlds: [country, urban, highway], mount_tilt_deg: 4.0}
  - {prefix: j03, trajectory: 03.txt, chunk_scans: 40, every_scans: 70, first_scan: 60, seed: 183000, worlds: [urban, country]}
  - {prefix: j04, trajectory: 04.txt, chunk_scans: 40, every_scans: 70, first_scan: 60, seed: 184000, worlds: [country, urban], mount_tilt_deg: 4.0}
  - {prefix: j05, trajectory: 05.txt, chunk_scans: 40, every_scans: 70, first_scan: 60, seed: 185000, worlds: [urban, country, highway]}
  - {prefix: j06, trajectory: 06.txt, chunk_scans: 40, every_scans: 70, first_scan: 60, seed: 186000, worlds: [country, urban, country], mount_tilt_deg: 4.0}
  - {prefix: j07, trajectory: 07.txt, chunk_scans: 40, every_scans: 70, first_scan: 60, seed: 187000, worlds: [country, highway]}
