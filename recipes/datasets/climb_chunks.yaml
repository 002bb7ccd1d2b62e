# 109 drives that rise at a steady rate of up to 2 m/s (climb_mps; 0.2 m a scan), the road
# under them following where the car moves: pieces of KITTI 00-07 and random drives with stops,
# a third of them with the sensor tilted by up to 4 deg.
#   cnnslam dataset recipes/datasets/climb_chunks.yaml -o data/enc-climb --encoded 1.0 [--shard 0/2]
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
