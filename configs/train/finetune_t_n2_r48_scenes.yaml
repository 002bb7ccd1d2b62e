# Stage after finetune_t_n2_r48_mirror.yaml: the same network and recipe with 9,360 more
# scans through new worlds (configs/dataset/extra3_chunks.yaml), because the shipped CNN-t erred
# 0.058 m a frame on its training drives against 0.097 m on the test logs; and the intensity
# channel scaled by a random gain or dropped, because with it zeroed that CNN-t read 11 % of the
# distance of test log 08 (71 % with it doubled): it tracked the reflectance more than the
# geometry, and the real KITTI reflectance is not the simulator's. In order:
#   (finetune_t_n2_r48_mirror.yaml: its last.pt in runs/finetune-t-n2-r48-mirror)
#   cnnslam dataset configs/dataset/extra3_chunks.yaml -o data/enc-extra3 --encoded 1.0
#   cnnslam train configs/train/finetune_t_n2_r48_scenes.yaml   # this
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
  train: [enc/*.images.npy, enc-extra/*.images.npy, enc-extra3/*.images.npy]
  val: [sim/08.mcap, sim/09.mcap, sim/10.mcap]
  cache_dir: data/cache
  augment_yaw_deg: 5.0
  augment_mirror_prob: 0.5
  augment_intensity_gain: 1.5
  augment_intensity_drop_prob: 0.1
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
  dir: runs/finetune-t-n2-r48-scenes
  resume: false
  progress: false
seed: 5
init_from: runs/finetune-t-n2-r48-mirror/last.pt
threads: 2
device: cpu
