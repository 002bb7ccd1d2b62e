# Fine-tuning of the shipped CNN-t (made by default.yaml): the same drives, every weight
# starting from cnnslam/weights/cnn_t.pt, no dropout (its error on training drives is its error
# on the test logs, ~0.1-0.15 m a frame: it underfits), a fresh cosine schedule from a lower rate.
#   cnnslam train configs/train/finetune_t.yaml
#   python tools/export_model.py runs/finetune-t/last.pt cnnslam/weights/cnn_t.pt --half
network:
  kind: t              # t: translation, R: rotation, Rt: both
  n_previous: 1        # N previous frames paired with the current one (Table I: N = 1..7)
  channels: [16, 32, 64]  # conv widths; 64 x 360 input -> 64 x 8 x 45 features per pair
  hidden: 128          # fully connected layer
  dropout: 0.0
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
  epochs: 11
  max_minutes: 50
  batch_size: 32       # per process under torchrun
  lr: 0.001
  lr_schedule: cosine
  lr_min: 1.0e-5
  weight_decay: 1.0e-5
  loss: mse            # L2 on the mean; the log-variance regresses the detached residual
                       # (NLL let the net explain errors away with a large variance)
  grad_clip: 10.0
  max_val_samples: 600 # evenly spaced over 08-10
output:
  dir: runs/finetune-t
  resume: false
  progress: true
seed: 1
init_from: cnnslam/weights/cnn_t.pt
threads: 2
device: cpu
