# Yaw classifier step 3: the features pooled in 8 azimuth sectors of 45 deg before scoring,
# the convolutions from step 2 and fresh scoring layers, the same data.
network:
  kind: classifier
  axis: z
  max_deg: 5.7
  n_classes: 57
  channels: [16, 32, 64]
  sectors: 8
encoding:
  n_rings: null
  resolution_deg: 0.2
data:
  root: data
  train: ["enc-yaw-kitti/*.images.npy"]
  val: [sim/08.mcap, sim/09.mcap, sim/10.mcap]
  cache_dir: data/cache
  classifier_uniform_classes: true
  classifier_candidates: 8
optim:
  epochs: 10
  batch_size: 8
  lr: 0.0005
  lr_schedule: cosine
  lr_min: 1.0e-5
  max_steps_per_epoch: 150
  max_val_samples: 150
output:
  dir: runs/classifiers/03_yaw_sectors
  resume: true
seed: 1
init_cnn_from: runs/classifiers/02_yaw_kitti/last.pt
threads: 2
