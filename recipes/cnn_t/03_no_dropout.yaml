# CNN-t step 3: every weight of step 2 trained on without dropout, a fresh cosine schedule.
network:
  kind: t
  n_previous: 1
  channels: [16, 32, 64]
  hidden: 128
  dropout: 0.0
  batch_norm: true
encoding:
  n_rings: null
  resolution_deg: 1.0
  height_norm_m: 3.0
  min_depth_m: 1.0
data:
  root: data
  train: ["enc/*.images.npy"]
  val: [sim/08.mcap, sim/09.mcap, sim/10.mcap]
  cache_dir: data/cache
  augment_yaw_deg: 5.0
optim:
  epochs: 11
  batch_size: 32
  lr: 0.001
  lr_schedule: cosine
  lr_min: 1.0e-5
  weight_decay: 1.0e-5
  loss: mse
  grad_clip: 10.0
  max_val_samples: 600
output:
  dir: runs/cnn_t/03_no_dropout
  resume: true
seed: 1
init_from: runs/cnn_t/02_base.pt
threads: 2
device: cpu
