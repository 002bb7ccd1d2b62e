# The shipped model (CNN-Rt, paper Sec. III-B: translation and rotation from one network; the
# pipeline reads its translation, and its rotation for logs without IMU) trained on the suite
# written by `cnnslam dataset`: sequences 00-07 train, 08-10 validation, as the paper splits KITTI.
# About 25 min on 2 CPU cores (~50 s an epoch of 120 batches), plus a one-time encoding of
# the logs into data/cache. The shipped file is the LAST checkpoint (08-10 are monitored, not
# used to pick a checkpoint).
network:
  kind: Rt             # t: translation, R: rotation, Rt: both
  n_previous: 1        # N previous frames paired with the current one (Table I: N = 1..7)
  channels: [16, 32, 64]  # conv widths; 64 x 360 input -> 64 x 8 x 45 features per pair
  hidden: 128          # fully connected layer
  dropout: 0.2
encoding:
  n_rings: null        # null: from the first training log (16/32/64/128)
  resolution_deg: 1.0  # R: 360 columns
  height_norm_m: 3.0   # H
  min_depth_m: 1.0
data:
  root: data/sim
  train: [00.mcap, 01.mcap, 02.mcap, 03.mcap, 04.mcap, 05.mcap, 06.mcap, 07.mcap]
  val: [08.mcap, 09.mcap, 10.mcap]
  cache_dir: data/cache   # encoded matrices, one .npy per log and encoder setting
  augment_yaw_deg: 5.0      # random column shift up to +-5 deg (targets turn with it)
optim:
  epochs: 30
  batch_size: 16       # per process under torchrun
  lr: 0.001
  weight_decay: 1.0e-5
  loss: mse            # L2 on the mean; the log-variance regresses the detached residual
                       # (NLL let the net explain errors away with a large variance)
  mse_warmup_epochs: 1
  grad_clip: 10.0
  max_steps_per_epoch: 120  # 1920 random samples an epoch: ~2 min on 2 cores (64 x 360)
  max_val_samples: 600     # evenly spaced over 08-10
output:
  dir: runs/train-default
  resume: false
  progress: true
seed: 0
threads: 2
device: cpu
