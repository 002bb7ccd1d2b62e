# Hills for CNN-t (session 29): the drives climb and descend grades of up to 12 %, the car pitched
# along its road. The held-out trajectories 09 and 10 hold grades over 8 % in 12 and 21 % of
# their scans, KITTI 00-07 in 6 %; fresh 10's last eighth (0.30 m a scan up +11.6 %) reads 17 %
# long, 1.3 % when the same drive is flattened. climb_chunks.yaml's ramps keep the car level.
# KITTI 00-07 pieces from first_scan 50 and random drives from rest, through worlds no other set
# drives (seeds 230000-238000), half of the pieces with a tilted mount.
# 268 drives, 10,720 scans (about 2.9 GB):
#   cnnslam dataset configs/dataset/hills_chunks.yaml -o data/enc-hills --encoded 1.0 [--shard 0/2]
root: ../../../shared/data/kitti_odometry/poses
defaults:
  sensor: hdl64e
  moving_objects: true
  split: train
  hill_grade: 0.12
chunks:
  - {prefix: h00, trajectory: 00.txt, chunk_scans: 40, every_scans: 70, first_scan: 50, seed: 230000, worlds: [country, urban, highway, country], mount_tilt_deg: 4.0}
  - {prefix: h01, trajectory: 01.txt, chunk_scans: 40, every_scans: 70, first_scan: 50, seed: 231000, worlds: [highway, country]}
  - {prefix: h02, trajectory: 02.txt, chunk_scans: 40, every_scans: 70, first_scan: 50, seed: 232000, worlds: [country, urban, highway], mount_tilt_deg: 4.0}
  - {prefix: h03, trajectory: 03.txt, chunk_scans: 40, every_scans: 70, first_scan: 50, seed: 233000, worlds: [urban, country]}
  - {prefix: h04, trajectory: 04.txt, chunk_scans: 40, every_scans: 70, first_scan: 50, seed: 234000, worlds: [country, urban], mount_tilt_deg: 4.0}
  - {prefix: h05, trajectory: 05.txt, chunk_scans: 40, every_scans: 70, first_scan: 50, seed: 235000, worlds: [urban, country, highway]}
  - {prefix: h06, trajectory: 06.txt, chunk_scans: 40, every_scans: 70, first_scan: 50, seed: 236000, worlds: [country, urban, country], mount_tilt_deg: 4.0}
  - {prefix: h07, trajectory: 07.txt, chunk_scans: 40, every_scans: 70, first_scan: 50, seed: 237000, worlds: [country, highway]}
  - {prefix: hd, seconds: 4.0, count: 40, seed: 238000, worlds: [country, urban, highway]}
