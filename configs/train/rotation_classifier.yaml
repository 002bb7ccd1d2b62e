# Yaw classifier (paper Sec. III-C) on 0.2 deg matrices (1800 columns). The paper's 56 classes
# over +-5.6 deg put class centres between cones; 57 classes over +-5.7 deg keep them on whole
# cones so that candidates are column shifts of the cached matrices.
# Heavy: 57 candidates of 64 x 1800 per sample, ~1.5 s forward on 2 CPU threads; a GPU recipe
# (device: cuda, or torchrun with several GPUs).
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
  root: data/sim
  train: [00.mcap, 01.mcap, 02.mcap, 03.mcap, 04.mcap, 05.mcap, 06.mcap, 07.mcap]
  val: [08.mcap, 09.mcap, 10.mcap]
  cache_dir: data/cache
optim:
  epochs: 5
  batch_size: 2
  lr: 0.001
  max_steps_per_epoch: 100
  max_val_samples: 100
output:
  dir: runs/train-yaw-classifier
  progress: true
seed: 0
threads: 2
