# Pitch classifier: as step 5 about the sensor's y axis.
network:
  kind: classifier
  axis: y
  max_deg: 1.3
  n_classes: 13
  channels: [16, 32, 64]
  sectors: 8
encoding:
  n_rings: null
  resolution_deg: 0.2
data:
  root: data/sim
  train:
    - "00.mcap"
    - "01.mcap"
    - "02.mcap"
    - "03.mcap"
    - "04.mcap"
    - "05.mcap"
    - "06.mcap"
    - "07.mcap"
  val: ["08.mcap", "09.mcap", "10.mcap"]
  cache_dir: data/cache
  classifier_uniform_classes: true
  classifier_candidates: 6
optim:
  epochs: 8
  batch_size: 8
  lr: 0.0005
  lr_schedule: cosine
  lr_min: 1.0e-5
  max_steps_per_epoch: 100
  max_val_samples: 120
output:
  dir: runs/classifiers/07_pitch
  resume: true
seed: 3
init_cnn_from: runs/classifiers/03_yaw_sectors/last.pt
threads: 2
