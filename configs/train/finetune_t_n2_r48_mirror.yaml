# Stage after finetune_t_n2_r48.yaml: the same data and network, every other sample seen in the
# mirror (the world reflected left-right, y -> -y: datasets.mirror_frames / mirror_motion), which
# shows the network twice as many distinct scenes without a new drive. In order:
#   (finetune_t_n2_r48.yaml: its last.pt in runs/finetune-t-n2-r48)
#   cnnslam train configs/train/finetune_t_n2_r48_mirror.yaml   # this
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
  train: [enc/*.images.npy, enc-extra/*.images.npy]
  val: [sim/08.mcap, sim/09.mcap, sim/10.mcap]
  cache_dir: data/cache
  augment_yaw_deg: 5.0
  augment_mirror_prob: 0.5
optim:
  epochs: 10
  max_steps_per_epoch: 400
  max_minutes: 48      # a CPU budget (2 cores)
  batch_size: 32
  lr: 0.0002
  lr_schedule: cosine
  lr_min: 1.0e-5
  weight_decay: 1.0e-5
  loss: mse
  grad_clip: 10.0
  max_val_samples: 600
output:
  dir: runs/finetune-t-n2-r48-mirror
  resume: false
  progress: false
seed: 4
init_from: runs/finetune-t-n2-r48/last.pt
threads: 2
device: cpu
