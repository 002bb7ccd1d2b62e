# CNN-t step 6: every weight of step 5 trained on, without dropout.
network:
  kind: t
  n_previous: 2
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
  epochs: 10
  max_steps_per_epoch: 400
  batch_size: 32
  lr: 0.0005
  lr_schedule: cosine
  lr_min: 1.0e-5
  weight_decay: 1.0e-5
  loss: mse
  grad_clip: 10.0
  max_val_samples: 600
output:
  dir: runs/cnn_t/06_n2
  resume: true
seed: 2
init_from: runs/cnn_t/05_n2_head/last.pt
threads: 2
device: cpu
