# Stage after finetune_t_n2_fast_ema.yaml: finetune_t_n2_convoy_all.yaml's network and recipe
# on its six sets and 113 more drives through country worlds (configs/dataset/country_chunks.yaml),
# the scenes of the shipped model's worst held-out logs, 6 epochs. In order:
#   git show 0eec2ad:cnnslam/weights/cnn_t.pt > runs/cnn-t-n2-fast-ema.pt   # that stage's export
#   (the six encoded sets as in finetune_t_n2_convoy_all.yaml)
#   cnnslam dataset configs/dataset/country_chunks.yaml -o data/enc-country --encoded 1.0
#   cnnslam train configs/train/finetune_t_n2_country.yaml   # this
#   python tools/export_model.py runs/finetune-t-n2-country/ema.pt cnnslam/weights/cnn_t.pt \
#       --half --recipe configs/train/finetune_t_n2_country.yaml
# Tried, not shipped (session 13, 6 epochs of 259-505 s, 33 min): ema_val_t_err_m 0.0737 0.0706
# 0.0699 0.0709 0.0712 0.0708. ema.pt over the six 1000-scan logs 2.11 % (after epoch 4: 2.06)
# against the shipped 2.14 %: the country logs better (fresh 09 2.76 / 10 3.43 against 2.97 /
# 3.67, long 10 1.54 against 1.83), the urban 08 worse (long 1.85 against 1.46); on the 300-scan
# logs 2.80 % against 2.38. A margin of 0.03 point is within what models of the same frame error
# differ by, so the shipped model stays.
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
          enc-fast/*.images.npy, enc-convoy/*.images.npy, enc-country/*.images.npy]
  val: [sim/08.mcap, sim/09.mcap, sim/10.mcap]
  cache_dir: data/cache
  augment_yaw_deg: 5.0
  augment_mirror_prob: 0.5
  augment_intensity_gain: 1.5
  augment_intensity_drop_prob: 0.1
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
  dir: runs/finetune-t-n2-country
  resume: false
  progress: false
seed: 19
init_from: runs/cnn-t-n2-fast-ema.pt
threads: 2
device: cpu
