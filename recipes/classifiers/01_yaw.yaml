# Yaw classifier step 1 (paper Sec. III-C) on 0.2 deg matrices (1800 columns): 57 classes over
# +-5.7 deg, so that the class centres are whole cones and the candidates column shifts. Each
# sample scores 8 candidates (the true class, two neighbours each side, random others), its
# current frame turned so that the targets spread over all classes.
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
  train: ["enc-yaw/*.images.npy"]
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
output:
  dir: runs/classifiers/01_yaw
  resume: true
seed: 0
threads: 2
