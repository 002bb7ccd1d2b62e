# A deeper CNN part (session 18). Every stage since session 16 added worlds, and the last
# (finetune_t_n2_more_worlds4.yaml) no longer helped: 1.54 % over the six 1000-scan logs against
# 1.47 %. The network erred as much on its own training drives as on new ones (it underfits),
# so this stage adds capacity instead of data: two residual 3x3 convolutions at 45 x 8 x 64
# after the last pooling (network.extra_convs, parts.ResidualConv), which start as the identity,
# so training begins from the shipped model's outputs. The same data, schedule and budget as
# finetune_t_n2_more_worlds4.yaml, so the two compare. In order:
#   python tools/export_model.py runs/finetune-t-n2-more-worlds3/ema.pt \
#       runs/cnn-t-n2-deep2-init.pt --extra-convs 2
#   cnnslam train configs/train/finetune_t_n2_deep2.yaml   # this
#   tools/eval_checkpoint.py runs/finetune-t-n2-deep2/ema.pt --data data/sim-long \
#       data/sim-fresh --cache-dir data/cache-long data/cache-fresh
#   python tools/export_model.py runs/finetune-t-n2-deep2/ema.pt cnnslam/weights/cnn_t.pt \
#       --half --recipe configs/train/finetune_t_n2_deep2.yaml
# Shipped (session 18, 10 epochs of 253-312 s, 45 min, 130,796 samples): ema_val_t_err_m 0.0636
# 0.0624 0.0613 0.0607 0.0620 0.0611 0.0611 0.0613 0.0606 0.0606. The export (float16) over the
# six 1000-scan logs 1.37 % (long 1.05 / 1.68 / 0.87, fresh 0.93 / 1.74 / 1.84) against 1.47 %
# for the model before and 1.54 % for the plain network on the same data; 300-scan logs 1.72 %.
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
  epochs: 10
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
  dir: runs/finetune-t-n2-deep2
  resume: false
  progress: false
seed: 41
init_from: runs/cnn-t-n2-deep2-init.pt
threads: 2
device: cpu
