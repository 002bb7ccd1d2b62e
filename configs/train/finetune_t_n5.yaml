# Stage after finetune_t_n2_fast_ema.yaml (the shipped model): the same network grown to the
# paper's N = 5 previous frames (Sec. III-B, Table I) and every weight trained, the CNN part
# included (finetune_t_n5_head.yaml and tools/probe_far_pairs.py: the N = 2 CNN part's features of
# the older pairs give a head nothing to read). The new pairs' FC columns start at zero, so
# training starts from the N = 2 model's outputs. A step costs 2-3x the N = 2 one (five pairs
# through the CNN part and back). In order:
#   git show 0eec2ad:cnnslam/weights/cnn_t.pt > runs/cnn-t-n2-fast-ema.pt   # the shipped export
#   python tools/export_model.py runs/cnn-t-n2-fast-ema.pt runs/cnn-t-n5-init.pt --n-previous 5
#   cnnslam train configs/train/finetune_t_n5.yaml   # this
# Tried, not shipped (session 14; 3 epochs of 200 steps, 581 / 374 / 365 s, 22 min): val_t_err_m
# 0.116 0.083 0.081, ema 0.0781 0.0757 0.0759 against 0.071 at the start; ema.pt 3.09 % on the
# 300-scan logs, 2.44 % over the six 1000-scan logs (shipped 2.38 / 2.14 %). 600 steps are far
# fewer than the N = 2 model's training; this stage is for a longer budget (a GPU session).
network:
  kind: t
  n_previous: 5
  channels: [16, 32, 64]
  hidden: 128
  fc_rank: 48
  dropout: 0.0
  batch_norm: true
encoding:
  n_rings: null
  resolution_deg: 1.0
  height_norm_m: 3.0
  min_depth_m: 1.0
data:
  root: data
  train: [enc/*.images.npy, enc-extra/*.images.npy, enc-extra3/*.images.npy, enc-fast/*.images.npy]
  val: [sim/08.mcap, sim/09.mcap, sim/10.mcap]
  cache_dir: data/cache
  augment_yaw_deg: 5.0
  augment_mirror_prob: 0.5
  augment_intensity_gain: 1.5
  augment_intensity_drop_prob: 0.1
optim:
  epochs: 3
  max_steps_per_epoch: 200
  max_minutes: 25      # a CPU budget (2 cores)
  batch_size: 32
  lr: 7.0e-5
  lr_schedule: cosine
  lr_min: 7.0e-6
  ema_decay: 0.995    # about the last 200 steps
  weight_decay: 1.0e-5
  loss: mse
  grad_clip: 10.0
  max_val_samples: 600
output:
  dir: runs/finetune-t-n5
  resume: false
  progress: false
seed: 15
init_from: runs/cnn-t-n5-init.pt
threads: 2
device: cpu
