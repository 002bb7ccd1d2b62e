# The pitch classifier (paper Sec. III-C: 13 classes of 0.2 deg over +-1.3 deg about the
# sensor's y axis). Each candidate is scan n's points turned by the class angle and encoded
# at 0.2 deg, so it trains from the logs' points (cached once in data/cache), not from matrices;
# every target is drawn uniformly over the classes by a further turn of the points (KITTI's
# pitch a sweep is mostly within one class). Convolutions from the yaw classifier's run, the
# scoring layers fresh. In order:
#   cnnslam dataset configs/dataset/default_model.yaml -o data/sim   # the logs
#   (rotation_classifier_sectors.yaml: its last.pt in runs/train-yaw-classifier-sectors)
#   cnnslam train configs/train/rotation_classifier_pitch.yaml    # this
#   python tools/export_model.py runs/train-pitch-classifier/last.pt \
#       benchmarks/models/pitch_classifier.pt --recipe configs/train/rotation_classifier_pitch.yaml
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
  train: [00.mcap, 01.mcap, 02.mcap, 03.mcap, 04.mcap, 05.mcap, 06.mcap, 07.mcap]
  val: [08.mcap, 09.mcap, 10.mcap]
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
  max_minutes: 25
output:
  dir: runs/train-pitch-classifier
  progress: false
seed: 3
init_cnn_from: runs/train-yaw-classifier-sectors/last.pt
threads: 2
