# The 32-beam CNN-t (cnn_t32.pt), adapt's starting point for 32-beam sensors and the
# mapper's CNN-t for them: the convolutions of the shipped 64-beam CNN-t (its CNN part reads any
# number of rings, Sec. III-B) and a new fully connected head, trained on the simulated drives of
# recipes/datasets/beams32_chunks.yaml. The loss is the NLL after one epoch of MSE, so that
# the head learns the variance the graph's translation factors take.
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
  n_rings: 32
  resolution_deg: 1.0
  height_norm_m: 3.0
  min_depth_m: 1.0
data:
  root: data
  train: ["enc-32/?k*.images.npy", "enc-32/?t*.images.npy", "enc-32/?car-*.images.npy"]
  val: ["enc-32/?v08-*.images.npy"]
  cache_dir: data/cache
  strides: [1, 2]
  augment_yaw_deg: 5.0
  augment_mirror_prob: 0.5
  augment_intensity_gain: 1.5
  augment_intensity_drop_prob: 0.1
  augment_world_scale: 1.15
optim:
  epochs: 30
  max_steps_per_epoch: 200
  batch_size: 32
  lr: 5.0e-4
  lr_schedule: cosine
  lr_min: 2.0e-5
  ema_decay: 0.995
  loss: nll
  mse_warmup_epochs: 1
  distance_weight_m: 0.2
  grad_clip: 10.0
  max_val_samples: 400
  select: val_t_err_m
output:
  dir: runs/cnn_t32/01_from_cnn_t
  resume: true
seed: 32
init_cnn_from: runs/cnn_t/cnn_t.pt
threads: 2
device: cpu
