# Stage after finetune_t_n2_fast_ema.yaml: finetune_t_n2_convoy_all.yaml's data, network and
# recipe with speed-balanced draws (data.speed_balance: 0.5: a sample's weight count(its 0.2 m
# speed bin)^-0.5, which moves the training sweeps above 1.3 m from 15 % to 28 %, the mean
# sweep from 0.79 to 1.00 m), 6 epochs. On the fresh held-out logs (test_fresh.yaml) the
# shipped model read 09's 316 sweeps above 1.3 m 6 % short (all of that log's shortfall) and
# sweeps under 0.3 m 23-36 % long: an MSE network reads an ambiguous motion towards the speeds
# it saw most. The stride stage (finetune_t_n2_stride.yaml) moved that prior too far.
#   git show 0eec2ad:cnnslam/weights/cnn_t.pt > runs/cnn-t-n2-fast-ema.pt   # that stage's export
#   (the six encoded sets as in finetune_t_n2_convoy_all.yaml)
#   cnnslam train configs/train/finetune_t_n2_speed.yaml   # this
# Tried, stopped after 1 of 6 epochs (session 13, 239 s): ema_val_t_err_m 0.0770, and ema.pt
# pooled 4.03 % over the six 1000-scan logs (shipped 2.14 %), every log read long (path 1.01-1.10
# of the true; fresh 10 1.10). Like the stride stage, a shift of the training speeds shifts what
# the network reads on every log: it reads the speed largely from its prior, not the scans.
network:
  kind: t
  n_previous: 2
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
  train: [enc/*.images.npy, enc-extra/*.images.npy, enc-extra3/*.images.npy, enc-climb/*.images.npy,
          enc-fast/*.images.npy, enc-convoy/*.images.npy]
  val: [sim/08.mcap, sim/09.mcap, sim/10.mcap]
  cache_dir: data/cache
  augment_yaw_deg: 5.0
  augment_mirror_prob: 0.5
  augment_intensity_gain: 1.5
  augment_intensity_drop_prob: 0.1
  speed_balance: 0.5   # weights count(0.2 m speed bin)^-0.5
optim:
  epochs: 6
  max_steps_per_epoch: 400
  max_minutes: 90      # a CPU budget (2 cores)
  batch_size: 32
  lr: 7.0e-5
  lr_schedule: cosine
  lr_min: 7.0e-6
  ema_decay: 0.998    # about the last 500 steps
  weight_decay: 1.0e-5
  loss: mse
  grad_clip: 10.0
  max_val_samples: 600
output:
  dir: runs/finetune-t-n2-speed
  resume: false
  progress: false
seed: 19
init_from: runs/cnn-t-n2-fast-ema.pt
threads: 2
device: cpu
