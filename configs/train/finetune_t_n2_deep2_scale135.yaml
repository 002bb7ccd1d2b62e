# The world scaled more in training (session 20). Every model since session 15 reads the six
# 1000-scan logs with the same spread of path ratios (0.98-1.02, std 1.4 %): a network trained on
# other inputs (finetune_t_n2_deep2_depth.yaml) moved all six by about -1 % and kept the spread.
# Part of each log's error goes with its speed (bins of 62 sweeps: correlation -0.45 with the
# speed, slow ones read long): the pull towards the common speeds. A world scaled about the
# sensor shows a scene at another speed, so the wider the scales, the less a scene's look tells
# its speed: data.augment_world_scale from 1.15 to 1.35. From the shipped model, the seven newest
# sets and the schedule of finetune_t_n2_deep2_mid2.yaml, so the three compare. In order:
#   cnnslam train configs/train/finetune_t_n2_deep2_scale135.yaml   # this
#   tools/eval_checkpoint.py runs/finetune-t-n2-deep2-scale135/ema.pt --data data/sim-long \
#       data/sim-fresh --cache-dir data/cache-long data/cache-fresh
# Tried (session 20, 9 epochs, 41 min, the first slowed to 385 s by another job, then 248-265 s):
# ema_val_t_err_m 0.0625 0.0614 0.0632 0.0630 0.0644 0.0640 0.0653 0.0631 0.0633 (the shipped
# model 0.0606). The float16 export over the six 1000-scan logs 1.57 % (long 1.38 / 1.94 /
# 0.85, fresh 1.22 / 1.71 / 2.27; path ratios 1.004 / 1.015 / 1.012, 0.992 / 0.988 / 1.022, std
# 1.2 % against 1.35 %) against 1.37 %; 300-scan logs 2.35 % against 1.72; the real KITTI pair
# 0.56 m forward of 0.86, the nearest of any model (shipped 0.49). Not shipped.
network:
  kind: t
  n_previous: 2
  channels: [16, 32, 64]
  extra_convs: 2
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
  train: [enc-extra6/*.images.npy, enc-extra7/*.images.npy, enc-extra8/*.images.npy,
         enc-extra9/*.images.npy, enc-extra10/*.images.npy, enc-extra11/*.images.npy,
         enc-extra12/*.images.npy]
  val: [sim/08.mcap, sim/09.mcap, sim/10.mcap]
  cache_dir: data/cache
  augment_yaw_deg: 5.0
  augment_mirror_prob: 0.5
  augment_intensity_gain: 1.5
  augment_intensity_drop_prob: 0.1
  augment_world_scale: 1.35
optim:
  epochs: 9
  max_steps_per_epoch: 400
  max_minutes: 55      # a CPU budget (2 cores)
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
  dir: runs/finetune-t-n2-deep2-scale135
  resume: false
  progress: false
seed: 45
init_from: cnnslam/weights/cnn_t.pt
threads: 2
device: cpu
