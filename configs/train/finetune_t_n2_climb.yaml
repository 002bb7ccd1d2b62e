# Stage after finetune_t_n2_r48_long.yaml: the same N = 2 network trained on with the climbing
# drives added (configs/dataset/climb_chunks.yaml: steady vertical rates up to 2 m/s). The
# model before read the first 100 scans of test log 08, which rise 0.18 m a scan, as rising
# half as fast and moving forward 20-40 % too slowly. In order:
#   git show 8eebda0:cnnslam/weights/cnn_t.pt > runs/cnn-t-n2-8eebda0.pt   # that stage's export
#   cnnslam dataset configs/dataset/climb_chunks.yaml -o data/enc-climb --encoded 1.0
#   cnnslam train configs/train/finetune_t_n2_climb.yaml   # this
#   python tools/export_model.py runs/finetune-t-n2-climb/last.pt cnnslam/weights/cnn_t.pt \
#       --half --recipe configs/train/finetune_t_n2_climb.yaml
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
  train: [enc/*.images.npy, enc-extra/*.images.npy, enc-extra3/*.images.npy, enc-climb/*.images.npy]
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
  lr: 0.0001
  lr_schedule: cosine
  lr_min: 1.0e-5
  weight_decay: 1.0e-5
  loss: mse
  grad_clip: 10.0
  max_val_samples: 600
output:
  dir: runs/finetune-t-n2-climb
  resume: false
  progress: false
seed: 11
init_from: runs/cnn-t-n2-8eebda0.pt
threads: 2
device: cpu
