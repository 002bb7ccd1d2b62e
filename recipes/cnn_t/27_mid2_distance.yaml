# CNN-t step 27: the network of step 26 (two more residual convolutions before the last
# convolution, the identity at the start) trained on with each sample's loss weighted by
# (1 + c) / (|t| + c), c = optim.distance_weight_m, as the KITTI metric counts an error per metre.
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
  train:
    - "enc/*.images.npy"
    - "enc-pieces/[rt]*.images.npy"
    - "enc-pieces/s*.images.npy"
    - "enc-climb/*.images.npy"
    - "enc-fast/*.images.npy"
    - "enc-pieces/e*.images.npy"
    - "enc-pieces/f*.images.npy"
    - "enc-worlds/g*.images.npy"
    - "enc-worlds/h*.images.npy"
    - "enc-worlds/j*.images.npy"
    - "enc-worlds/m*.images.npy"
    - "enc-worlds/n*.images.npy"
    - "enc-worlds/p*.images.npy"
    - "enc-worlds/q*.images.npy"
  val: [sim/08.mcap, sim/09.mcap, sim/10.mcap]
  cache_dir: data/cache
  augment_yaw_deg: 5.0
  augment_mirror_prob: 0.5
  augment_intensity_gain: 1.5
  augment_intensity_drop_prob: 0.1
  augment_world_scale: 1.15
optim:
  epochs: 10
  max_steps_per_epoch: 400
  batch_size: 32
  lr: 7.0e-5
  lr_schedule: cosine
  lr_min: 7.0e-6
  ema_decay: 0.998
  weight_decay: 1.0e-5
  loss: mse
  distance_weight_m: 0.2
  grad_clip: 10.0
  max_val_samples: 600
output:
  dir: runs/cnn_t/27_mid2_distance
  resume: true
seed: 47
init_from: runs/cnn_t/26_mid2_init.pt
threads: 2
device: cpu
