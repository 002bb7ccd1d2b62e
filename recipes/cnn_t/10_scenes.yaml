# CNN-t step 10: step 9 trained on with the pieces s added and each sample's intensity
# scaled by a gain in [1/1.5, 1.5] (log-uniform) or, for one in ten, zeroed.
network:
  kind: t
  n_previous: 2
  channels: [16, 32, 64]
  hidden: 128
  fc_rank: 48
  dropout: 0.0
  batch_norm: true
encoding:
  n_rings: null
  resolution_deg: 1.0
  height_norm_m: 3.0
  min_depth_m: 1.0
data:
  root: data
  train: ["enc/*.images.npy", "enc-pieces/[rt]*.images.npy", "enc-pieces/s*.images.npy"]
  val: [sim/08.mcap, sim/09.mcap, sim/10.mcap]
  cache_dir: data/cache
  augment_yaw_deg: 5.0
  augment_mirror_prob: 0.5
  augment_intensity_gain: 1.5
  augment_intensity_drop_prob: 0.1
optim:
  epochs: 10
  max_steps_per_epoch: 400
  batch_size: 32
  lr: 0.0002
  lr_schedule: cosine
  lr_min: 1.0e-5
  weight_decay: 1.0e-5
  loss: mse
  grad_clip: 10.0
  max_val_samples: 600
output:
  dir: runs/cnn_t/10_scenes
  resume: true
seed: 5
init_from: runs/cnn_t/09_mirror/last.pt
threads: 2
device: cpu
