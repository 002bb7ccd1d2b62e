# Stage after finetune_t_n2_fast_ema.yaml: finetune_t_n2_convoy_all.yaml's data, network and
# recipe with the drift term added (data.drift_window, optim.drift_loss_weight): batches of four
# runs of eight consecutive frames of a drive, and a loss on each run's summed error besides
# the per-frame one. The KITTI metric scores drift over 100-800 m, and the shipped model's
# errors persist (lag-1 autocorrelation 0.65-0.70 of the forward error on the 1000-scan test
# logs, its 100-scan sums off by 1.9-3.4 m); the convoy stage lowered the mean error a frame
# but drifted more. In order:
#   git show 0eec2ad:cnnslam/weights/cnn_t.pt > runs/cnn-t-n2-fast-ema.pt   # that stage's export
#   (the six encoded sets as in finetune_t_n2_convoy_all.yaml)
#   cnnslam train configs/train/finetune_t_n2_drift.yaml   # this
#   python tools/export_model.py runs/finetune-t-n2-drift/ema.pt cnnslam/weights/cnn_t.pt \
#       --half --recipe configs/train/finetune_t_n2_drift.yaml
# Tried, not shipped (session 13, 8 epochs of 253-437 s, 43 min): ema_val_t_err_m 0.0741 0.0685
# 0.0693 0.0682 0.0686 0.0683 0.0687 0.0690, the lowest of any stage, but more drift: pooled
# t_err of ema.pt on the 300-scan logs 2.66 % (last.pt 2.29 %), on the 1000-scan logs
# (test_long.yaml) 2.06 % (last.pt 2.14), on the fresh ones (test_fresh.yaml) 2.85 % (last.pt
# 3.03), against the shipped model's 2.38 / 1.80 / 2.49 and the convoy stage's 2.54 / 1.92 /
# 2.28. It reads 08 short (path 0.96-0.98 of the true on the 1000-scan logs).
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
          enc-fast/*.images.npy, enc-convoy/*.images.npy]
  val: [sim/08.mcap, sim/09.mcap, sim/10.mcap]
  cache_dir: data/cache
  augment_yaw_deg: 5.0
  augment_mirror_prob: 0.5
  augment_intensity_gain: 1.5
  augment_intensity_drop_prob: 0.1
  drift_window: 8     # runs of 8 frames, 4 a batch of 32
optim:
  epochs: 8
  max_steps_per_epoch: 400
  max_minutes: 90      # a CPU budget (2 cores)
  batch_size: 32
  lr: 7.0e-5
  lr_schedule: cosine
  lr_min: 7.0e-6
  ema_decay: 0.998    # about the last 500 steps
  drift_loss_weight: 1.0
  weight_decay: 1.0e-5
  loss: mse
  grad_clip: 10.0
  max_val_samples: 600
output:
  dir: runs/finetune-t-n2-drift
  resume: false
  progress: false
seed: 19
init_from: runs/cnn-t-n2-fast-ema.pt
threads: 2
device: cpu
