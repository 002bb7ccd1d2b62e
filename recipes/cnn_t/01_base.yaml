# CNN-t step 1 (paper Sec. III-B): N = 1 from random weights, on the 490 short drives; the
# simulated logs 08-10 validate (monitored only: the last checkpoint goes on).
network:
  kind: t
  n_previous: 1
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
  train: ["enc/*.images.npy"]
  val: [sim/08.mcap, sim/09.mcap, sim/10.mcap]
  cache_dir: data/cache
  augment_yaw_deg: 5.0
optim:
  epochs: 10
  batch_size: 32
  lr: 0.002
  lr_schedule: cosine
  lr_min: 1.0e-5
  weight_decay: 1.0e-5
  loss: mse
  mse_warmup_epochs: 1
  grad_clip: 10.0
  max_val_samples: 600
output:
  dir: runs/cnn_t/01_base
  resume: true
seed: 0
threads: 2
device: cpu
