# The loss per metre driven (session 21). The KITTI metric divides each segment's error by its
# length, so a frame's error counts per metre; the plain mean over frames weighs a slow step's
# error as much as a fast one's, and slow stretches read long (bins of 62 sweeps: correlation
# -0.45 of the forward error's share with the speed). optim.distance_weight_m 0.2 weights each
# sample by 1.2 / (|t| + 0.2): a 0.3 m step 2.4, a 1 m step 1, a 2 m step 0.55. Otherwise
# finetune_t_n2_deep2_7sets.yaml (its control), run beside it, one thread each. In order:
#   cnnslam train configs/train/finetune_t_n2_deep2_dist.yaml   # this
#   tools/eval_checkpoint.py runs/finetune-t-n2-deep2-dist/ema.pt --data data/sim-long \
#       data/sim-fresh --cache-dir data/cache-long data/cache-fresh
# Tried (session 21, 9 epochs beside its control, 92 min): ema_val_t_err_m 0.0677 0.0597 0.0585
# 0.0583 0.0581 0.0582 0.0582 0.0585 0.0593, the lowest of any stage. Its ema.pt over the six
# 1000-scan logs 1.53 % (long 1.36 / 1.62 / 0.74, fresh 1.58 / 2.02 / 1.71) against the control's
# 1.72 %, a lower frame error on all six; not shipped (the shipped model, on all fourteen sets,
# 1.37 %). With finetune_t_n2_deep2_mid2.yaml (1.52 %, the same seven sets) the largest gain over
# the control; the next stage: this weight on the fourteen sets.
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
  augment_world_scale: 1.15
optim:
  epochs: 9
  max_steps_per_epoch: 400
  max_minutes: 100     # a CPU budget (1 core: two runs side by side)
  batch_size: 32
  lr: 7.0e-5
  lr_schedule: cosine
  lr_min: 7.0e-6
  ema_decay: 0.998    # about the last 500 steps
  weight_decay: 1.0e-5
  loss: mse
  distance_weight_m: 0.2
  grad_clip: 10.0
  max_val_samples: 600
output:
  dir: runs/finetune-t-n2-deep2-dist
  resume: false
  progress: false
seed: 46
init_from: cnnslam/weights/cnn_t.pt
threads: 1
device: cpu
