# Held-out logs for the speed response of CNN-t (session 27): random drives through new worlds
# (seeds no training set uses), two cruising from standing to up to 25 m/s with stops, one on
# a main road at 13-24 m/s (drive_style fast), and `cnnslam demo`'s drive (urban, seed 7, 12 s,
# standing to 19 m/s). The KITTI 08-10 logs stay mostly under 1.5 m a sweep; these cover
# 0-2.4 m. `--by-speed` prints the length read along the true steps over the true length per
# bin of the step length.
#   cnnslam dataset configs/dataset/test_speed.yaml -o data/sim-speed   # ~2 min in 2 shards (--shard 0/2, 1/2)
#   python tools/eval_checkpoint.py cnnslam/weights/cnn_t.pt --data data/sim-speed \
#       --cache-dir data/cache-speed --sequences s1 s2 s3 demo --by-speed
defaults:
  sensor: hdl64e
  imu_grade: oxts-rt3003
  moving_objects: true
  split: test
sequences:
  - {name: s1, world: urban, seconds: 60.0, seed: 900001}
  - {name: s2, world: country, seconds: 60.0, seed: 900002}
  - {name: s3, world: highway, seconds: 40.0, seed: 900003, drive_style: fast}
  - {name: demo, world: urban, seconds: 12.0, seed: 7}
