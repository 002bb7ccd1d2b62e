# The shipped translation model: CNN-t (paper Sec. III-B), N = 1, trained on many short simulated
# drives, each through its own world (configs/dataset/train_chunks.yaml, 490 drives, 22800 scans),
# so that it must read the motion from the two frames rather than recognise the place. Validation
# on the simulated KITTI 08-10 test logs (configs/dataset/default_model.yaml), monitored only: the
# shipped file is the LAST checkpoint. On 2 CPU cores: ~3 min an epoch of 697 batches.
#   cnnslam dataset configs/dataset/train_chunks.yaml -o data/enc --encoded 1.0
#   cnnslam dataset configs/dataset/default_model.yaml -o data/sim     # the test logs
#   cnnslam train configs/train/default.yaml
network:
  kind: t              # t: translation, R: rotation, Rt: both
  n_previous: 1        # N previous frames paired with the current one (Table I: N = 1..7)
  channels: [16, 32, 64]  # conv widths; 64 x 360 input -> 64 x 8 x 45 features per pair
  hidden: 128          # fully connected layer
  dropout: 0.2
  batch_norm: true     # before each ReLU: in a 600-step A/B, validation error 0.38 m vs 0.59 m
encoding:
  n_rings: null        # null: from the first training sequence (16/32/64/128)
  resolution_deg: 1.0  # R: 360 columns
  height_norm_m: 3.0   # H
  min_depth_m: 1.0
data:
  root: data
  train: [enc/*.images.npy]   # written by `cnnslam dataset --encoded`
  val: [sim/08.mcap, sim/09.mcap, sim/10.mcap]
  cache_dir: data/cache       # the validation logs' matrices
  augment_yaw_deg: 5.0        # random column shift up to +-5 deg (targets turn with it)
optim:
  epochs: 10
  batch_size: 32       # per process under torchrun
  lr: 0.002
  lr_schedule: cosine
  lr_min: 1.0e-5
  weight_decay: 1.0e-5
  loss: mse            # L2 on the mean; the log-variance regresses the detached residual
                       # (NLL let the net explain errors away with a large variance)
  mse_warmup_epochs: 1
  grad_clip: 10.0
  max_val_samples: 600 # evenly spaced over 08-10
output:
  dir: runs/train-t
  resume: false
  progress: true
  keep_epochs: false  # true: also ema-eN.pt (last-eN.pt) after each epoch N, to compare later
seed: 0
threads: 2
device: cpu
