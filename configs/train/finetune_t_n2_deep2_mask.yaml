# Where the cells hold points (session 21). The encoder fills empty cells by linear
# interpolation along the row (Sec. III-A), 12 % of an HDL-64 sweep's at 1 deg, and the matrix
# does not say which: GICP on one point per cell gives fresh 09 / long 09 2.30 / 1.48 % with the
# interpolated cells and 1.45 / 1.06 % without them (raw scans 0.26 / 0.39 %). network.filled_mask
# gives the first layer each frame's mask of the cells with points, derived inside the network
# (an interpolated cell lies on the line between its row neighbours in all three channels), so the
# encodings and caches stay as they are; its kernel starts at zero (tools/export_model.py
# --filled-mask) and trains at 10 times the rate. Otherwise finetune_t_n2_deep2_7sets.yaml, its
# control. In order:
#   python tools/export_model.py cnnslam/weights/cnn_t.pt runs/cnn-t-n2-deep2-mask-init.pt \
#       --filled-mask
#   cnnslam train configs/train/finetune_t_n2_deep2_mask.yaml   # this
#   tools/eval_checkpoint.py runs/finetune-t-n2-deep2-mask/ema.pt --data data/sim-long \
#       data/sim-fresh --cache-dir data/cache-long data/cache-fresh
# Not run yet: session 21 stopped it after 4 minutes to rebuild the seven older sets instead.
network:
  kind: t
  n_previous: 2
  channels: [16, 32, 64]
  extra_convs: 2
  hidden: 128
  fc_rank: 48
  dropout: 0.0
  batch_norm: true
  filled_mask: true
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
  augment_world_scale: 1.15
optim:
  epochs: 9
  max_steps_per_epoch: 400
  max_minutes: 38      # a CPU budget (2 cores)
  batch_size: 32
  lr: 7.0e-5
  lr_schedule: cosine
  lr_min: 7.0e-6
  ema_decay: 0.998    # about the last 500 steps
  weight_decay: 1.0e-5
  loss: mse
  mask_kernel_lr_scale: 10.0
  grad_clip: 10.0
  max_val_samples: 600
output:
  dir: runs/finetune-t-n2-deep2-mask
  resume: false
  progress: false
seed: 46
init_from: runs/cnn-t-n2-deep2-mask-init.pt
threads: 2
device: cpu
