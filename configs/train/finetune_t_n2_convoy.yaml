# Stage after finetune_t_n2_fast_ema.yaml: the same N = 2 network and recipe with the convoy
# drives added (configs/dataset/convoy_chunks.yaml: cars that keep pace beside, ahead of or
# behind the sensor; test log 08 loses 1.2 points of t_err to one such car). In order:
#   git show 0eec2ad:cnnslam/weights/cnn_t.pt > runs/cnn-t-n2-fast-ema.pt   # that stage's export
#   cnnslam dataset configs/dataset/convoy_chunks.yaml -o data/enc-convoy --encoded 1.0
#   cnnslam train configs/train/finetune_t_n2_convoy.yaml   # this
#   python tools/export_model.py runs/finetune-t-n2-convoy/ema.pt cnnslam/weights/cnn_t.pt \
#       --half --recipe configs/train/finetune_t_n2_convoy.yaml
# Tried, not shipped (session 10; 4 of 5 epochs in the 40-minute budget, 563-681 s an epoch):
# ema_val_t_err_m 0.0746 0.0717 0.0704 0.0711; ema.pt 08 2.16 / 09 2.52 / 10 2.70, pooled 2.44 %
# against the shipped model's 2.35 % (08 2.77 / 09 1.98 / 10 2.39). 08, with its car alongside,
# gained; 10 read 3.4 % long (ratio 1.034). Next: the same with all six sets, enc-extra's
# junction turns included.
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
  # enc-extra and enc-extra3 left out: this stage ran in a checkout that had to regenerate its
  # data, and the session's time held four of the six sets.
  train: [enc/*.images.npy, enc-climb/*.images.npy, enc-fast/*.images.npy, enc-convoy/*.images.npy]
  val: [sim/08.mcap, sim/09.mcap, sim/10.mcap]
  cache_dir: data/cache
  augment_yaw_deg: 5.0
  augment_mirror_prob: 0.5
  augment_intensity_gain: 1.5
  augment_intensity_drop_prob: 0.1
optim:
  epochs: 5
  max_steps_per_epoch: 400
  max_minutes: 40      # a CPU budget (2 cores)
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
  dir: runs/finetune-t-n2-convoy
  resume: false
  progress: false
seed: 19
init_from: runs/cnn-t-n2-fast-ema.pt
threads: 2
device: cpu
