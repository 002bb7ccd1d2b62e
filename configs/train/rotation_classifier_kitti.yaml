# The yaw classifier of rotation_classifier.yaml trained on at KITTI speeds (yaw_kitti_chunks.yaml:
# 128 pieces of the real 00-07 trajectories through new worlds), where the first one read turns
# 0.2-0.4 deg too far left. In order:
#   (rotation_classifier.yaml's run exported, as shipped until commit 1e754d1:
#    git show 599578d:benchmarks/models/yaw_classifier.pt > runs/yaw-classifier-first.pt)
#   cnnslam dataset configs/dataset/yaw_kitti_chunks.yaml -o data/enc-yaw-kitti --encoded 0.2
#   cnnslam train configs/train/rotation_classifier_kitti.yaml       # this
# Then rotation_classifier_sectors.yaml (the shipped one) starts from its convolutions.
network:
  kind: classifier
  axis: z
  max_deg: 5.7
  n_classes: 57
  channels: [16, 32, 64]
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
  epochs: 8
  batch_size: 8
  lr: 0.0005
  lr_schedule: cosine
  lr_min: 1.0e-5
  max_steps_per_epoch: 150
  max_val_samples: 150
  max_minutes: 35
output:
  dir: runs/train-yaw-classifier-kitti
  progress: false
seed: 1
init_from: runs/yaw-classifier-first.pt
threads: 2
