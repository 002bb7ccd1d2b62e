# Refiner step 3: step 2 trained on drives no CNN-t saw (worlds sets x and y), the older frames
# warped with each cell moved to the ring nearest its new elevation (refine_warp: elevation),
# the error of each warp the shipped CNN-t's own on that drive (refine_first_pass) plus a
# smaller draw than step 1's. The last drives of set y validate.
network:
  kind: t
  n_previous: 2
  channels: [16, 32, 64]
  extra_convs: 2
  mid_convs: 2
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
  train: ["enc-worlds/x*.images.npy", "enc-worlds/y0[0-6]*.images.npy"]
  val: ["enc-worlds/y07*.images.npy"]
  cache_dir: data/cache
  augment_yaw_deg: 5.0
  augment_mirror_prob: 0.5
  augment_intensity_gain: 1.5
  augment_intensity_drop_prob: 0.1
  augment_world_scale: 1.15
  refine_first_pass: runs/cnn_t/cnn_t.pt
  refine_sigma_m: [0.03, 0.015, 0.015]
  refine_rel: 0.02
  refine_warp: elevation
optim:
  epochs: 5
  max_steps_per_epoch: 400
  batch_size: 32
  lr: 0.0002
  lr_schedule: cosine
  lr_min: 1.0e-5
  ema_decay: 0.998
  weight_decay: 1.0e-5
  loss: mse
  grad_clip: 10.0
  max_val_samples: 600
output:
  dir: runs/cnn_t_refine/03_by_elevation
  resume: true
seed: 55
init_from: runs/cnn_t_refine/02_refine.pt
threads: 2
device: cpu
