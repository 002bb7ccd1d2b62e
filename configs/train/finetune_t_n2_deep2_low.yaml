# deep2 trained on at a lower rate (session 18): the shipped model (finetune_t_n2_deep2.yaml)'s
# moving average, 5 more epochs on the same fourteen sets, a cosine from 3e-5 to 3e-6 (a restart
# at 7e-5 is what the other stages used). In order:
#   (finetune_t_n2_deep2.yaml, then)
#   cnnslam train configs/train/finetune_t_n2_deep2_low.yaml   # this
#   tools/eval_checkpoint.py runs/finetune-t-n2-deep2-low/ema.pt --data data/sim-long \
#       data/sim-fresh --cache-dir data/cache-long data/cache-fresh   # ship if it beats deep2
# Trained, not shipped (session 18, 5 epochs of 246-280 s, 21 min): ema_val_t_err_m 0.0617
# 0.0613 0.0601 0.0601 0.0598. The export over the six 1000-scan logs 1.34 % (long 0.99 / 1.65 /
# 1.10, fresh 0.78 / 1.49 / 2.03) against deep2's 1.37 %, better on three logs and worse on two;
# 300-scan logs 1.78 % against 1.72 %. Closer than the float16 rounding moves these figures.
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
  train: [enc/*.images.npy, enc-extra/*.images.npy, enc-extra3/*.images.npy, enc-climb/*.images.npy,
         enc-fast/*.images.npy, enc-extra4/*.images.npy, enc-extra5/*.images.npy,
         enc-extra6/*.images.npy, enc-extra7/*.images.npy, enc-extra8/*.images.npy,
         enc-extra9/*.images.npy, enc-extra10/*.images.npy, enc-extra11/*.images.npy,
         enc-extra12/*.images.npy]
  val: [sim/08.mcap, sim/09.mcap, sim/10.mcap]
  cache_dir: data/cache
  augment_yaw_deg: 5.0
  augment_mirror_prob: 0.5
  augment_intensity_gain: 1.5
  augment_intensity_drop_prob: 0.1
  augment_world_scale: 1.15
optim:
  epochs: 5
  max_steps_per_epoch: 400
  max_minutes: 27      # a CPU budget (2 cores)
  batch_size: 32
  lr: 3.0e-5
  lr_schedule: cosine
  lr_min: 3.0e-6
  ema_decay: 0.998    # about the last 500 steps
  weight_decay: 1.0e-5
  loss: mse
  grad_clip: 10.0
  max_val_samples: 600
output:
  dir: runs/finetune-t-n2-deep2-low
  resume: false
  progress: false
seed: 47
init_from: runs/finetune-t-n2-deep2/ema.pt
threads: 2
device: cpu
