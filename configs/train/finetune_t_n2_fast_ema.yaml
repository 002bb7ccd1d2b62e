# Stage after finetune_t_n2_climb.yaml: the same N = 2 network trained on with the fast drives
# added (configs/dataset/fast_chunks.yaml: KITTI 01/04/06 pieces, most sweeps above 1.4 m) at a
# lower learning rate, and the moving average of the weights (ema.pt) is what ships: the stage
# before read a different scale after each epoch (pooled t_err 3.38 % after epoch 4, 3.50 % at
# the end). In order:
#   git show 0fecffd:cnnslam/weights/cnn_t.pt > runs/cnn-t-n2-climb.pt   # that stage's export
#   cnnslam dataset configs/dataset/fast_chunks.yaml -o data/enc-fast --encoded 1.0
#   cnnslam train configs/train/finetune_t_n2_fast_ema.yaml   # this
#   python tools/export_model.py runs/finetune-t-n2-fast-ema/ema.pt cnnslam/weights/cnn_t.pt \
#       --half --recipe configs/train/finetune_t_n2_fast_ema.yaml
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
         enc-fast/*.images.npy]
  val: [sim/08.mcap, sim/09.mcap, sim/10.mcap]
  cache_dir: data/cache
  augment_yaw_deg: 5.0
  augment_mirror_prob: 0.5
  augment_intensity_gain: 1.5
  augment_intensity_drop_prob: 0.1
optim:
  epochs: 9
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
  dir: runs/finetune-t-n2-fast-ema
  resume: false
  progress: false
seed: 13
init_from: runs/cnn-t-n2-climb.pt
threads: 2
device: cpu
