# CNN-R (paper Sec. III-B): rotation of frame n in frame n-1 regressed as a rotation vector,
# for runs without an IMU. Same data and split as default.yaml.
network:
  kind: R
  n_previous: 1
  channels: [16, 32, 64]
  hidden: 128
  dropout: 0.2
encoding:
  n_rings: null
  resolution_deg: 1.0
  height_norm_m: 3.0
  min_depth_m: 1.0
data:
  root: data/sim
  train: [00.mcap, 01.mcap, 02.mcap, 03.mcap, 04.mcap, 05.mcap, 06.mcap, 07.mcap]
  val: [08.mcap, 09.mcap, 10.mcap]
  cache_dir: data/cache
  augment_yaw_deg: 5.0      # random column shift up to +-5 deg (targets turn with it)
optim:
  epochs: 10
  batch_size: 16
  lr: 0.001
  loss: nll
  mse_warmup_epochs: 1
  max_steps_per_epoch: 120
  max_val_samples: 600
output:
  dir: runs/train-rotation
  progress: true
seed: 0
threads: 2
