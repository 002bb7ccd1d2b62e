# Yaw classifier (paper Sec. III-C) on 0.2 deg matrices (1800 columns). The paper's 56 classes
# over +-5.6 deg put class centres between cones; 57 classes over +-5.7 deg keep them on whole
# cones so that candidates are column shifts of the cached matrices.
#   cnnslam dataset configs/dataset/yaw_chunks.yaml -o data/enc-yaw --encoded 0.2
#   cnnslam train configs/train/rotation_classifier.yaml
# Heavy: scoring all 57 candidates of 64 x 1800 takes ~0.3 s a frame on 2 CPU threads, so a
# training sample scores 8 of them (the true class, its neighbours, random others) and its
# current frame is turned so that the targets spread over all classes.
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
  train: [enc-yaw/*.images.npy]
  val: [sim/08.mcap, sim/09.mcap, sim/10.mcap]
  cache_dir: data/cache
  classifier_uniform_classes: true
  classifier_candidates: 8
optim:
  epochs: 6
  batch_size: 8
  lr: 0.001
  lr_schedule: cosine
  lr_min: 1.0e-5
  max_steps_per_epoch: 150
  max_val_samples: 120
  max_minutes: 30
output:
  dir: runs/train-yaw-classifier
  progress: true
seed: 0
threads: 2
