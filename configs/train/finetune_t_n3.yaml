# Stage after finetune_t_n2_r48_scenes.yaml: the same network grown to N = 3 previous frames
# (the paper's error falls with N, Table I; it ships N = 5). The pair (n, n-3) sees three times
# the motion of (n, n-1), so slow frames, where the N = 2 model read simulated 08 0.1 m a frame
# short, carry more signal. The new pair's weights start at zero, so training starts from the
# N = 2 model's outputs. Result (session 8; 59 min, 14 of them the first epoch, run before
# nn/allocator.py): pooled t_err 5.03 % against the N = 2 model's 4.81 % (mean error a frame
# 0.093 against 0.090 m): not shipped. In order:
#   (the N = 2 model: cnnslam/weights/cnn_t.pt of commit 6e65ed5, see its recipe)
#   python tools/export_model.py cnnslam/weights/cnn_t.pt runs/cnn-t-n3-init.pt --n-previous 3 \
#       --recipe configs/train/finetune_t_n3.yaml
#   cnnslam train configs/train/finetune_t_n3.yaml   # this
#   python tools/export_model.py runs/finetune-t-n3/last.pt cnnslam/weights/cnn_t.pt --half \
#       --recipe configs/train/finetune_t_n3.yaml
network:
  kind: t
  n_previous: 3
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
  train: [enc/*.images.npy, enc-extra/*.images.npy, enc-extra3/*.images.npy]
  val: [sim/08.mcap, sim/09.mcap, sim/10.mcap]
  cache_dir: data/cache
  augment_yaw_deg: 5.0
  augment_mirror_prob: 0.5
  augment_intensity_gain: 1.5
  augment_intensity_drop_prob: 0.1
optim:
  epochs: 10
  max_steps_per_epoch: 400
  max_minutes: 85      # a CPU budget (2 cores); N = 3 costs 1.5x the N = 2 step
  batch_size: 32
  lr: 0.0002
  lr_schedule: cosine
  lr_min: 1.0e-5
  weight_decay: 1.0e-5
  loss: mse
  grad_clip: 10.0
  max_val_samples: 600
output:
  dir: runs/finetune-t-n3
  resume: false
  progress: false
seed: 6
init_from: runs/cnn-t-n3-init.pt
threads: 2
device: cpu
