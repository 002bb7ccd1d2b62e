# Held-out logs of the model card: 08-10 of sim_logs.yaml (the same worlds and seeds) for 1000
# scans (820-1030 m), so that the KITTI metric has segments of 100-800 m as on real KITTI.
#   cnnslam dataset recipes/datasets/test_long.yaml -o data/sim-long [--shard 0/2]
root: ../../../shared/data/kitti_odometry/poses   # trajectories are relative to this folder
defaults:
  sensor: hdl64e
  imu_grade: oxts-rt3003
  moving_objects: true
  max_scans: 1000
sequences:
  - {name: "08", split: test, world: urban, trajectory: 08.txt, seed: 108}
  - {name: "09", split: test, world: country, trajectory: 09.txt, seed: 109}
  - {name: "10", split: test, world: country, trajectory: 10.txt, seed: 110}
