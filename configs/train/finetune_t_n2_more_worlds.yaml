# Stage after finetune_t_n2_world_scenes.yaml (session 16): its moving average trained on with
# 456 more drives through new worlds (configs/dataset/extra5_chunks.yaml, extra6_chunks.yaml:
# the KITTI 00-07 pieces between the earlier sets' ones). Session 15's 234 new worlds were what
# moved the held-out logs most. In order:
#   (finetune_t_n2_world_scenes.yaml, then)
#   cnnslam dataset configs/dataset/extra5_chunks.yaml -o data/enc-extra5 --encoded 1.0
#   cnnslam dataset configs/dataset/extra6_chunks.yaml -o data/enc-extra6 --encoded 1.0
#   cnnslam train configs/train/finetune_t_n2_more_worlds.yaml   # this
#   python tools/export_model.py runs/finetune-t-n2-more-worlds/ema.pt cnnslam/weights/cnn_t.pt \
#       --half --recipe configs/train/finetune_t_n2_more_worlds.yaml
# Shipped (session 16, 13 epochs of 230-360 s, 58 min): ema_val_t_err_m 0.0672 0.0669 0.0682
# 0.0677 0.0677 0.0683 0.0672 0.0683 0.0679 0.0679 0.0677 0.0672 0.0677 (the 300-scan logs move
# little). The export (float16) over the six 1000-scan logs 1.79 % (long 1.34 / 2.09 / 1.57,
# fresh 1.08 / 2.07 / 2.53) against the model before's 2.06 %; on the 300-scan logs 2.34 %
# against 2.45 %.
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
         enc-fast/*.images.npy, enc-extra4/*.images.npy, enc-extra5/*.images.npy,
         enc-extra6/*.images.npy]
  val: [sim/08.mcap, sim/09.mcap, sim/10.mcap]
  cache_dir: data/cache
  augment_yaw_deg: 5.0
  augment_mirror_prob: 0.5
  augment_intensity_gain: 1.5
  augment_intensity_drop_prob: 0.1
  augment_world_scale: 1.15
optim:
  epochs: 13
  max_steps_per_epoch: 400
  max_minutes: 62      # a CPU budget (2 cores)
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
  dir: runs/finetune-t-n2-more-worlds
  resume: false
  progress: false
seed: 23
init_from: runs/finetune-t-n2-world-scenes/ema.pt
threads: 2
device: cpu
