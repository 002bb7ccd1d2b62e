# CNN-t step 5: N = 2, the CNN part (the shared convolutions) from step 4 and a fresh fully
# connected head, 2 epochs of 100 batches. tools/train_table1.py trains Table I's networks
# from this config, N and the network kind set per run under a wall-time budget.
network:
  kind: t
  n_previous: 2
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
  epochs: 2
  max_steps_per_epoch: 100
  batch_size: 32
  lr: 0.0005
  loss: mse
  mse_warmup_epochs: 1
  bn_batches: 30
  max_val_samples: 300
output:
  dir: runs/cnn_t/05_n2_head
  resume: true
seed: 0
init_cnn_from: runs/cnn_t/04_n1.pt
threads: 2
device: cpu
