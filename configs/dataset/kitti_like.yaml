# A KITTI-like suite: the LiDAR follows the real KITTI odometry ground truth (train 00-07,
# test 08-10) through procedural worlds. An HDL-64E scan is ~1.9 MB in MCAP, so each sequence
# is truncated to max_scans (1000 scans = 100 s = ~1.9 GB); set max_scans: null for full length.
root: ../../../shared/data/kitti_odometry/poses   # trajectories are relative to this folder
defaults:
  sensor: hdl64e
  imu_grade: oxts-rt3003
  moving_objects: true
  max_scans: 1000
sequences:
  - {name: "00", split: train, world: urban, trajectory: 00.txt, seed: 100}
  - {name: "01", split: train, world: highway, trajectory: 01.txt, seed: 101}
  - {name: "02", split: train, world: country, trajectory: 02.txt, seed: 102}
  - {name: "03", split: train, world: country, trajectory: 03.txt, seed: 103}
  - {name: "04", split: train, world: highway, trajectory: 04.txt, seed: 104}
  - {name: "05", split: train, world: urban, trajectory: 05.txt, seed: 105}
  - {name: "06", split: train, world: urban, trajectory: 06.txt, seed: 106}
  - {name: "07", split: train, world: urban, trajectory: 07.txt, seed: 107}
  - {name: "08", split: test, world: urban, trajectory: 08.txt, seed: 108}
  - {name: "09", split: test, world: country, trajectory: 09.txt, seed: 109}
  - {name: "10", split: test, world: country, trajectory: 10.txt, seed: 110}
