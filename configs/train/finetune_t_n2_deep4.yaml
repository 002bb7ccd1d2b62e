# Deeper again (session 18): finetune_t_n2_deep2.yaml's two residual convolutions lowered the
# six 1000-scan logs from 1.47 % to 1.37 % (export) on the data and schedule that gave the plain
# network 1.54 %, so its moving average gets two more (extra_convs 4; the new ones start as the
# identity), the same data and schedule again. In order:
#   (finetune_t_n2_deep2.yaml, then)
#   python tools/export_model.py runs/finetune-t-n2-deep2/ema.pt runs/cnn-t-n2-deep4-init.pt \
#       --extra-convs 4
#   cnnslam train configs/train/finetune_t_n2_deep4.yaml   # this
#   tools/eval_checkpoint.py runs/finetune-t-n2-deep4/ema.pt --data data/sim-long \
#       data/sim-fresh --cache-dir data/cache-long data/cache-fresh   # ship if it beats deep2
# Trained, not shipped (session 18, 10 epochs of 286-358 s, 52 min): ema_val_t_err_m 0.0634
# 0.0611 0.0605 0.0599 0.0600 0.0593 0.0594 0.0594 0.0594 0.0594, lower than deep2's 0.0606, but
# the export over the six 1000-scan logs 1.40 % (long 1.12 / 1.63 / 0.75, fresh 1.02 / 1.75 /
# 2.04; float32 1.39 %) against deep2's 1.37 %: no better where it counts. 300-scan logs 1.52 %.
network:
  kind: t
  n_previous: 2
  channels: [16, 32, 64]
  extra_convs: 4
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
  dir: runs/finetune-t-n2-deep4
  resume: false
  progress: false
seed: 43
init_from: runs/cnn-t-n2-deep4-init.pt
threads: 2
device: cpu
