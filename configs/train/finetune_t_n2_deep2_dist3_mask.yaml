# Where the cells hold points, against finetune_t_n2_deep2_dist3.yaml (session 22): that run with
# network.filled_mask (finetune_t_n2_deep2_mask.yaml: the first layer also reads each frame's mask
# of the cells with points, its kernel zero at the start and trained at 10 times the rate), the
# same three sets, loss, seed and budget, so the two compare. In order:
#   python tools/export_model.py cnnslam/weights/cnn_t.pt runs/cnn-t-n2-deep2-mask-init.pt \
#       --filled-mask
#   cnnslam train configs/train/finetune_t_n2_deep2_dist3_mask.yaml   # this
#   tools/eval_checkpoint.py runs/finetune-t-n2-deep2-dist3-mask/ema.pt --data data/sim-long \
#       data/sim-fresh --cache-dir data/cache-long data/cache-fresh
# Tried (session 22, 6 epochs of 297-443 s, 35 min; ema.pt copied after each): ema_val_t_err_m
# 0.0636 0.0599 0.0603 0.0609 0.0610 0.0610. Over the six 1000-scan logs after epochs 3, 4, 5, 6:
# 1.50, 1.54, 1.53, 1.59 % against 1.52, 1.56, 1.55, 1.59 without the mask; the mask's kernel
# grew to a norm of 0.23 (the frames' kernel 5.75): read, but barely. No gain; not shipped.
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
  train: [enc-extra6/*.images.npy, enc-extra7/*.images.npy, enc-extra8/*.images.npy]
  val: [sim/08.mcap, sim/09.mcap, sim/10.mcap]
  cache_dir: data/cache
  augment_yaw_deg: 5.0
  augment_mirror_prob: 0.5
  augment_intensity_gain: 1.5
  augment_intensity_drop_prob: 0.1
  augment_world_scale: 1.15
optim:
  epochs: 6
  max_steps_per_epoch: 400
  max_minutes: 40      # a CPU budget (2 cores)
  batch_size: 32
  lr: 7.0e-5
  lr_schedule: cosine
  lr_min: 7.0e-6
  ema_decay: 0.998    # about the last 500 steps
  weight_decay: 1.0e-5
  loss: mse
  distance_weight_m: 0.2
  mask_kernel_lr_scale: 10.0
  grad_clip: 10.0
  max_val_samples: 600
output:
  dir: runs/finetune-t-n2-deep2-dist3-mask
  resume: false
  progress: false
seed: 46
init_from: runs/cnn-t-n2-deep2-mask-init.pt
threads: 2
device: cpu
