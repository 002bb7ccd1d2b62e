# Held-out logs of the model card: the trajectories 08-10 from later scans through worlds no
# training set drives (new seeds), 1000 scans each.
#   cnnslam dataset recipes/datasets/test_fresh.yaml -o data/sim-fresh [--shard 0/2]
root: ../../../shared/data/kitti_odometry/poses   # trajectories are relative to this folder
defaults:
  sensor: hdl64e
  imu_grade: oxts-rt3003
  moving_objects: true
  max_scans: 1000
sequences:
  - {name: "08", split: test, world: urban, trajectory: 08.txt, start_scan: 2000, seed: 308}
  - {name: "09", split: test, world: country, trajectory: 09.txt, start_scan: 591, seed: 309}
  - {name: "10", split: test, world: country, trajectory: 10.txt, start_scan: 201, seed: 310}
