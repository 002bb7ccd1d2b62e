# Simulated logs 00-10 (MCAP with IMU and ground truth): the LiDAR follows the real KITTI
# ground truth (the first 400 scans of 00-07, the first 300 of 08-10) through procedural worlds.
# 08-10 validate every regression step; 00-07 train the roll and pitch classifiers.
#   cnnslam dataset recipes/datasets/sim_logs.yaml -o data/sim
root: ../../../shared/data/kitti_odometry/poses   # trajectories are relative to this folder
defaults:
  sensor: hdl64e
  imu_grade: oxts-rt3003
  moving_objects: true
  max_scans: 400
sequences:
  - {name: "00", split: train, world: urban, trajectory: 00.txt, seed: 100}
  - {name: "01", split: train, world: highway, trajectory: 01.txt, seed: 101}
  - {name: "02", split: train, world: country, trajectory: 02.txt, seed: 102}
  - {name: "03", split: train, world: country, trajectory: 03.txt, seed: 103}
  - {name: "04", split: train, world: highway, trajectory: 04.txt, seed: 104}
  - {name: "05", split: train, world: urban, trajectory: 05.txt, seed: 105}
  - {name: "06", split: train, world: urban, trajectory: 06.txt, seed: 106}
  - {name: "07", split: train, world: urban, trajectory: 07.txt, seed: 107}
  - {name: "08", split: test, world: urban, trajectory: 08.txt, seed: 108, max_scans: 300}
  - {name: "09", split: test, world: country, trajectory: 09.txt, seed: 109, max_scans: 300}
  - {name: "10", split: test, world: country, trajectory: 10.txt, seed: 110, max_scans: 300}
