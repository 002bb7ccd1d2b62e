# CNN-R (paper Sec. III-B): the rotation of frame n in frame n-1 as a rotation vector (learned
# in degrees), N = 1, its CNN part from CNN-t's step 2 and a fresh head, on the 490 short drives.
network:
  kind: R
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
  epochs: 3
  batch_size: 32
  lr: 0.002
  lr_schedule: cosine
  lr_min: 1.0e-5
  loss: mse
  mse_warmup_epochs: 1
  max_val_samples: 600
output:
  dir: runs/cnn_r/01_rotation
  resume: true
seed: 0
init_cnn_from: runs/cnn_t/02_base.pt
threads: 2
device: cpu
