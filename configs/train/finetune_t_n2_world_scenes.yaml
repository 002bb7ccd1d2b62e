# Stage after finetune_t_n2_world.yaml: its moving average trained on with the world still
# scaled and 234 more drives through new worlds, most of them country ones
# (configs/dataset/extra4_chunks.yaml). The world-scaled model reads the scale from the geometry
# (its path ratio moves by under 2 % when the test logs are scaled by 0.9 or 1.1, the shipped
# model's by 3-9 %), but each log is still read a few per cent long or short as its scenes go.
# In order:
#   (finetune_t_n2_world.yaml, then)
#   cnnslam dataset configs/dataset/extra4_chunks.yaml -o data/enc-extra4 --encoded 1.0
#   cnnslam train configs/train/finetune_t_n2_world_scenes.yaml   # this
#   python tools/export_model.py runs/finetune-t-n2-world-scenes/ema.pt cnnslam/weights/cnn_t.pt \
#       --half --recipe configs/train/finetune_t_n2_world_scenes.yaml
# Shipped (session 15, 9 epochs of 220-260 s, 37 min): ema_val_t_err_m 0.0776 0.0715 0.0694
# 0.0683 0.0680 0.0680 0.0691 0.0686 0.0683. ema.pt (exported as float16) over the six 1000-scan
# logs 2.06 % (long 1.61 / 2.35 / 1.59, fresh 1.10 / 2.75 / 2.79) against 0eec2ad's 2.14 %, a
# lower frame error on five of the six; on the 300-scan logs 2.45 % against 2.38 %.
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
  train: [enc/*.images.npy, enc-extra/*.images.npy, enc-extra3/*.images.npy, enc-climb/*.images.npy,
         enc-fast/*.images.npy, enc-extra4/*.images.npy]
  val: [sim/08.mcap, sim/09.mcap, sim/10.mcap]
  cache_dir: data/cache
  augment_yaw_deg: 5.0
  augment_mirror_prob: 0.5
  augment_intensity_gain: 1.5
  augment_intensity_drop_prob: 0.1
  augment_world_scale: 1.15
optim:
  epochs: 9
  max_steps_per_epoch: 400
  max_minutes: 60      # a CPU budget (2 cores)
  batch_size: 32
  lr: 7.0e-5
  lr_schedule: cosine
  lr_min: 7.0e-6
  ema_decay: 0.998    # about the last 500 steps
  weight_decay: 1.0e-5
  loss: mse
  grad_clip: 10.0
  max_val_samples: 600
output:
  dir: runs/finetune-t-n2-world-scenes
  resume: false
  progress: false
seed: 19
init_from: runs/finetune-t-n2-world/ema.pt
threads: 2
device: cpu
