# Depth where the features are finer (session 19). The shipped model's two residual
# convolutions after the last pooling (finetune_t_n2_deep2.yaml) took the six 1000-scan logs
# from 1.47 to 1.37 %; four there (finetune_t_n2_deep4.yaml) gave no more (1.40 %). The error is
# in the forward step, a few cm in a metre, finer than the 8 x 45 grid after the last pooling
# (8 degrees a column). So two more residual 3x3 convolutions before the last convolution, at
# 16 x 90 x 32 (network.mid_convs), each the identity at the start, from the shipped model.
# The seven newest sets (extra6-extra12), the ones a fresh checkout rebuilds in about
# an hour on 2 cores; the shipped model has been trained on them and six more. In order:
#   git show e33c6ea:cnnslam/weights/cnn_t.pt > runs/cnn-t-n2-e33c6ea.pt   # the model before
#   python tools/export_model.py runs/cnn-t-n2-e33c6ea.pt runs/cnn-t-n2-deep2-mid2-init.pt \
#       --mid-convs 2
#   cnnslam train configs/train/finetune_t_n2_deep2_mid2.yaml   # this
#   tools/eval_checkpoint.py runs/finetune-t-n2-deep2-mid2/ema.pt --data data/sim-long \
#       data/sim-fresh --cache-dir data/cache-long data/cache-fresh
# Tried (session 19, 9 epochs of 254-287 s, 40 min): ema_val_t_err_m 0.0643 0.0611 0.0602 0.0613
# 0.0611 0.0605 0.0605 0.0608 0.0608; the float16 export over the six 1000-scan logs 1.52 %
# (long 1.08 / 1.75 / 0.76, fresh 1.17 / 1.85 / 2.57) against 1.37 % for the shipped model;
# 300-scan logs 1.66 % against 1.72. Not shipped.
network:
  kind: t
  n_previous: 2
  channels: [16, 32, 64]
  extra_convs: 2
  mid_convs: 2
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
  dir: runs/finetune-t-n2-deep2-mid2
  resume: false
  progress: false
seed: 43
init_from: runs/cnn-t-n2-deep2-mid2-init.pt
threads: 2
device: cpu
