# Stage after finetune_t_n2_fast_ema.yaml (the shipped model): the same network grown to the
# paper's N = 5 previous frames (Sec. III-B, Table I: its error falls with N), the CNN part
# frozen and only the fully connected head trained. The shipped model's error is mostly a
# persistent speed error of a few centimetres a sweep; the pair (n, n-5) spans five sweeps, so
# the same error in it is a fifth of the relative speed error. The new pairs' columns of the
# first FC layer start at zero, so training starts from the N = 2 model's outputs. A frozen step
# skips the convolutions' backward pass: 2x cheaper than a full N = 5 step, about as dear as a
# full N = 2 one. In order:
#   git show 0eec2ad:cnnslam/weights/cnn_t.pt > runs/cnn-t-n2-fast-ema.pt   # the shipped export
#   python tools/export_model.py runs/cnn-t-n2-fast-ema.pt runs/cnn-t-n5-init.pt --n-previous 5 \
#       --recipe configs/train/finetune_t_n5_head.yaml
#   cnnslam train configs/train/finetune_t_n5_head.yaml   # this
# Tried, not shipped (session 14; 6.4 min an epoch): at lr 2e-4 the validation frame error went
# from 0.071 to 0.180 m in one epoch; at 5e-5 (this file) val_t_err_m 0.092 0.079, ema 0.0748
# 0.0735, the training loss 0.436 0.442 against 0.431 at the start: the head's weights walk at
# random. Stopped after 2 of 7 epochs; ema.pt 3.06 % on the 300-scan logs, 2.70 % over the six
# 1000-scan logs (shipped 2.38 / 2.14 %). See cnnslam/weights/README.md, session 14.
network:
  kind: t
  n_previous: 5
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
  train: [enc/*.images.npy, enc-extra/*.images.npy, enc-extra3/*.images.npy, enc-fast/*.images.npy]
  val: [sim/08.mcap, sim/09.mcap, sim/10.mcap]
  cache_dir: data/cache
  augment_yaw_deg: 5.0
  augment_mirror_prob: 0.5
  augment_intensity_gain: 1.5
  augment_intensity_drop_prob: 0.1
optim:
  epochs: 7
  max_steps_per_epoch: 320
  max_minutes: 50      # a CPU budget (2 cores)
  batch_size: 32
  lr: 5.0e-5
  lr_schedule: cosine
  lr_min: 5.0e-6
  ema_decay: 0.998    # about the last 500 steps
  weight_decay: 1.0e-5
  loss: mse
  grad_clip: 10.0
  max_val_samples: 600
  freeze_cnn: true
output:
  dir: runs/finetune-t-n5-head
  resume: false
  progress: false
seed: 15
init_from: runs/cnn-t-n5-init.pt
threads: 2
device: cpu
