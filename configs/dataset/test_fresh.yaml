# Held-out logs that no model was ever chosen on: the test trajectories 08-10 from later scans,
# through new worlds (new seeds), 1000 scans each. Every stage since session 1 was shipped on
# whether it beat the one before on default_model.yaml's 300-scan logs, so the shipped model's
# figure there carries that choice; these logs measure it, and whatever is compared with it,
# without that bias (session 13).
#   cnnslam dataset configs/dataset/test_fresh.yaml -o data/sim-fresh   # ~5 min in 2 shards (--shard 0/2, 1/2)
#   python tools/eval_checkpoint.py cnnslam/weights/cnn_t.pt --data data/sim-fresh --cache-dir data/cache-fresh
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
