# Longer held-out logs: the test trajectories of default_model.yaml (same worlds and seeds) for
# their first 1000 scans instead of 300, so that the KITTI metric has segments of 100-800 m as on
# real KITTI (1207 of them pooled, against 98 of 100-300 m on the 300-scan logs).
#   cnnslam dataset configs/dataset/test_long.yaml -o data/sim-long   # ~5 min in 2 shards (--shard 0/2, 1/2)
#   python tools/eval_checkpoint.py cnnslam/weights/cnn_t.pt --data data/sim-long --cache-dir data/cache-long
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
