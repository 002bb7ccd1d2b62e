# Tiny recipe for tests and CI: synthetic in-memory worlds, two epochs, seconds on one core.
network:
  kind: t
  n_previous: 1
  channels: [8, 16, 32]
  hidden: 32
  dropout: 0.0
data:
  synthetic:
    train_sequences: 2
    val_sequences: 1
    frames: 24
    n_rings: 16  # rows of the encoded matrix
optim:
  epochs: 2
  batch_size: 8
  lr: 0.001
  loss: nll
  mse_warmup_epochs: 1
output:
  dir: runs/train-quick
seed: 0
threads: 1
