# The shipped yaw classifier (benchmarks/models/yaw_classifier.pt): Gamma's features pooled in 8
# azimuth sectors of 45 deg before scoring (network.sectors) instead of one global mean, so it can
# weigh the front and back, which forward motion hardly shifts, against the sides, which parallax
# shifts the opposite ways. Its convolutions start from rotation_classifier_kitti.yaml's run, its
# scoring layers fresh. In order:
#   cnnslam train configs/train/rotation_classifier.yaml          # on data/enc-yaw (yaw_chunks.yaml)
#   cnnslam train configs/train/rotation_classifier_kitti.yaml    # on data/enc-yaw-kitti
#   cnnslam train configs/train/rotation_classifier_sectors.yaml  # this, the same data
#   python tools/export_model.py runs/train-yaw-classifier-sectors/last.pt \
#       benchmarks/models/yaw_classifier.pt --half --recipe configs/train/rotation_classifier_sectors.yaml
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
  train: [enc-yaw-kitti/*.images.npy]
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
  max_minutes: 28
output:
  dir: runs/train-yaw-classifier-sectors
  progress: false
seed: 1
init_cnn_from: runs/train-yaw-classifier-kitti/last.pt
threads: 2
