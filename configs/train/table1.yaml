# Table I of the paper: CNN-t (CNN-R, CNN-Rt with --kind) for N = 1, 2, 3, 5, 7 previous frames
# under one training budget.
# Each network starts from the CNN part of the shipped N = 1 model (the shared convolutions) with
# a fresh fully connected head, then trains for the same wall time on the same drives; N is set
# per run by tools/train_table1.py (runs/table1[-R|-Rt]-nN/). A CPU budget, far below the paper's.
#   .venv/bin/python tools/train_table1.py --minutes 2 --kind t R Rt
# The report of 2026-12-16 ran it with the N = 1 CNN-t of commit 55ba67d; the shipped model
# is now N = 2 and deeper, so first:
#   git show 55ba67d:cnnslam/weights/cnn_t.pt > runs/cnn-t-55ba67d.pt
network:
  kind: t
  n_previous: 1        # set per run
  channels: [16, 32, 64]
  hidden: 128
  dropout: 0.2
  batch_norm: true
encoding:
  n_rings: null
  resolution_deg: 1.0
  height_norm_m: 3.0
  min_depth_m: 1.0
data:
  root: data
  train: [enc/*.images.npy]
  val: [sim/08.mcap, sim/09.mcap, sim/10.mcap]
  cache_dir: data/cache
  augment_yaw_deg: 5.0
optim:
  epochs: 1000         # ended by max_minutes
  max_minutes: 5.0     # the budget, per N (set by --minutes)
  max_steps_per_epoch: 100
  batch_size: 32
  lr: 0.0005
  loss: mse
  mse_warmup_epochs: 1
  bn_batches: 30
  max_val_samples: 300
init_cnn_from: runs/cnn-t-55ba67d.pt
output:
  dir: runs/table1      # + -nN
  progress: false
seed: 0
threads: 2
device: cpu
