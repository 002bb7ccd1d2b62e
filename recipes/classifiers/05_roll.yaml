# Roll classifier (paper Sec. III-C): 13 classes of 0.2 deg over +-1.3 deg about the sensor's x
# axis. Each candidate is scan n's points turned by the class angle and encoded again, so it
# trains from the logs' points (cached once in data/cache); each sample scores 6 candidates,
# both scans turned by a common random angle and scan n by a further one so that the targets
# spread over the classes. The convolutions from step 3, the scoring layers fresh.
network:
  kind: classifier
  axis: x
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
  dir: runs/classifiers/05_roll
  resume: true
seed: 2
init_cnn_from: runs/classifiers/03_yaw_sectors/last.pt
threads: 2
