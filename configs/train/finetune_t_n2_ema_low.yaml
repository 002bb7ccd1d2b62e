# Stage after finetune_t_n2_fast_ema.yaml: the same network and data trained on at a lower
# learning rate, the moving average shipped again. In order:
#   git show 0eec2ad:cnnslam/weights/cnn_t.pt > runs/cnn-t-n2-fast-ema.pt   # that stage's export
#   cnnslam train configs/train/finetune_t_n2_ema_low.yaml   # this
#   python tools/export_model.py runs/finetune-t-n2-ema-low/ema.pt cnnslam/weights/cnn_t.pt \
#       --half --recipe configs/train/finetune_t_n2_ema_low.yaml
# Tried, not shipped: after 3 of 9 epochs (the run was cut off) ema_val_t_err_m 0.0730 0.0719
# 0.0721 and the moving average scored a pooled KITTI t_err of 2.54 % against the shipped 2.38 %.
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
         enc-fast/*.images.npy]
  val: [sim/08.mcap, sim/09.mcap, sim/10.mcap]
  cache_dir: data/cache
  augment_yaw_deg: 5.0
  augment_mirror_prob: 0.5
  augment_intensity_gain: 1.5
  augment_intensity_drop_prob: 0.1
optim:
  epochs: 9
  max_steps_per_epoch: 400
  max_minutes: 40      # a CPU budget (2 cores)
  batch_size: 32
  lr: 4.0e-5
  lr_schedule: cosine
  lr_min: 4.0e-6
  ema_decay: 0.998    # about the last 500 steps
  weight_decay: 1.0e-5
  loss: mse
  grad_clip: 10.0
  max_val_samples: 600
output:
  dir: runs/finetune-t-n2-ema-low
  resume: false
  progress: false
seed: 17
init_from: runs/cnn-t-n2-fast-ema.pt
threads: 2
device: cpu
