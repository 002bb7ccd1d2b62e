# Vertical motion for CNN-t: the LiDAR rises at a steady rate of up to 2 m/s (0.2 m a scan),
# the road under it following where the car moves (ramps; the test log 08 follows KITTI 08's
# ground truth, whose first 100 poses rise 0.18 m a scan, also while the car stands). Rising
# only: a car sinking while it stands would go under its road. The other training sets
# hold |z| > 0.1 m a scan in under 3 % of their scans. Pieces of the real KITTI 00-07 speed and
# turn profiles plus random drives (with stops), a third of them with a tilted mount; new seeds.
#   cnnslam dataset configs/dataset/climb_chunks.yaml -o data/enc-climb --encoded 1.0 [--shard 0/2]
root: ../../../shared/data/kitti_odometry/poses
defaults:
  sensor: hdl64e
  moving_objects: true
  split: train
  climb_mps: 2.0
chunks:
  - {prefix: v00, trajectory: 00.txt, chunk_scans: 40, every_scans: 400, seed: 90000, worlds: [urban, country, highway]}
  - {prefix: v01, trajectory: 01.txt, chunk_scans: 40, every_scans: 300, seed: 91000, worlds: [highway, country], mount_tilt_deg: 4.0}
  - {prefix: v02, trajectory: 02.txt, chunk_scans: 40, every_scans: 400, seed: 92000, worlds: [country, urban, highway]}
  - {prefix: v03, trajectory: 03.txt, chunk_scans: 40, every_scans: 300, seed: 93000, worlds: [urban, country], mount_tilt_deg: 4.0}
  - {prefix: v04, trajectory: 04.txt, chunk_scans: 40, every_scans: 100, seed: 94000, worlds: [country, highway]}
  - {prefix: v05, trajectory: 05.txt, chunk_scans: 40, every_scans: 400, seed: 95000, worlds: [urban, country], mount_tilt_deg: 4.0}
  - {prefix: v06, trajectory: 06.txt, chunk_scans: 40, every_scans: 300, seed: 96000, worlds: [highway, urban]}
  - {prefix: v07, trajectory: 07.txt, chunk_scans: 40, every_scans: 300, seed: 97000, worlds: [country, urban]}
  - {prefix: vcar, seconds: 6.0, count: 40, seed: 98000, worlds: [urban, country, highway]}
  - {prefix: vtcar, seconds: 6.0, count: 20, seed: 99000, worlds: [country, urban, highway], mount_tilt_deg: 4.0}
