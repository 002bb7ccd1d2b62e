# Stage after finetune_t_n2_fast_ema.yaml: finetune_t_n2_convoy_all.yaml's data, network and
# recipe with the frame stride (data.augment_max_stride: 2): half the samples are frames n-4,
# n-2, n with the motion from n-2 to n, so every drive also shows twice its speed. On the fresh
# held-out logs (configs/dataset/test_fresh.yaml) the shipped model read the 316 sweeps of 09
# above 1.3 m 6 % short, all of that log's 2.6 % shortfall, and the training sets hold 14 % of
# their sweeps above 1.3 m. In order:
#   git show 0eec2ad:cnnslam/weights/cnn_t.pt > runs/cnn-t-n2-fast-ema.pt   # that stage's export
#   (the six encoded sets as in finetune_t_n2_convoy_all.yaml)
#   cnnslam train configs/train/finetune_t_n2_stride.yaml   # this
#   python tools/export_model.py runs/finetune-t-n2-stride/ema.pt cnnslam/weights/cnn_t.pt \
#       --half --recipe configs/train/finetune_t_n2_stride.yaml
# Tried, stopped after 2 of 8 epochs (session 13): ema_val_t_err_m 0.0880 0.0872 (the convoy
# stage: 0.0756 0.0709), and ema.pt after epoch 2 pooled 4.09 % over the six 1000-scan logs
# (shipped 2.14 %): fresh 09 improved (2.44 % against 2.97) but everything slower read long
# (fresh 10 path 1.10 of the true, long 10 1.06). The doubled motions moved the network's
# prior towards high speeds, and it reads the ambiguous sweeps towards it.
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
  augment_max_stride: 2   # pairs n-2s..n, s in {1, 2}: s times the motion
optim:
  epochs: 8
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
  dir: runs/finetune-t-n2-stride
  resume: false
  progress: false
seed: 19
init_from: runs/cnn-t-n2-fast-ema.pt
threads: 2
device: cpu
