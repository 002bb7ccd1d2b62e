# CNN-R (paper Sec. III-B): rotation of frame n in frame n-1 regressed as a rotation vector
# (learned in degrees), for logs without an IMU. Same drives and test logs as default.yaml; the
# CNN part starts from the shipped CNN-t's (the same convolutions read both motions).
#   git show eda0beb:cnnslam/weights/cnn_t.pt > runs/cnn-t-eda0beb.pt   # the N = 1 CNN-t of then
#   cnnslam train configs/train/rotation.yaml
#   python tools/export_model.py runs/train-r/last.pt cnnslam/weights/cnn_r.pt --half
network:
  kind: R
  n_previous: 1
  channels: [16, 32, 64]
  hidden: 128
  dropout: 0.2
  batch_norm: true
encoding:
  n_rings: null
  resolution_deg: 1.0
  height_norm_m: 3.0
  min_depth_m: 1.0
data:
  root: data
  train: [enc/*.images.npy]
  val: [sim/08.mcap, sim/09.mcap, sim/10.mcap]
  cache_dir: data/cache
  augment_yaw_deg: 5.0      # random column shift up to +-5 deg (targets turn with it)
optim:
  epochs: 3
  batch_size: 32
  lr: 0.002
  lr_schedule: cosine
  lr_min: 1.0e-5
  loss: mse
  mse_warmup_epochs: 1
  max_val_samples: 600
output:
  dir: runs/train-r
  progress: true
seed: 0
init_cnn_from: runs/cnn-t-eda0beb.pt
threads: 2
device: cpu
