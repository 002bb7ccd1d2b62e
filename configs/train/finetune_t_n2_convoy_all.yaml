# Stage after finetune_t_n2_fast_ema.yaml, second try of finetune_t_n2_convoy.yaml: the same
# N = 2 network and recipe, with the convoy drives (configs/dataset/convoy_chunks.yaml: cars that
# keep pace beside, ahead of or behind the sensor) added to all five earlier sets (enc-extra's
# junction turns and enc-extra3's new worlds included), 8 epochs (what 90 minutes hold on a slow
# 2-core machine). In order:
#   git show 0eec2ad:cnnslam/weights/cnn_t.pt > runs/cnn-t-n2-fast-ema.pt   # that stage's export
#   cnnslam dataset configs/dataset/extra_chunks.yaml -o data/enc-extra --encoded 1.0
#   cnnslam dataset configs/dataset/extra3_chunks.yaml -o data/enc-extra3 --encoded 1.0
#   cnnslam dataset configs/dataset/convoy_chunks.yaml -o data/enc-convoy --encoded 1.0
#   cnnslam train configs/train/finetune_t_n2_convoy_all.yaml   # this
#   python tools/export_model.py runs/finetune-t-n2-convoy-all/ema.pt cnnslam/weights/cnn_t.pt \
#       --half --recipe configs/train/finetune_t_n2_convoy_all.yaml
# Tried, not shipped (session 12, 8 epochs of 307-348 s, 43 min): ema_val_t_err_m 0.0756 0.0709
# 0.0690 0.0700 0.0705 0.0702 0.0705 0.0703; ema.pt 08 3.02 / 09 2.24 / 10 2.36, pooled 2.54 %
# (last.pt 2.58 %) against the shipped model's 2.38 % (08 2.86 / 09 1.98 / 10 2.39) on the same
# logs. Its mean error a frame is lower on all three logs (0.0766 / 0.0701 / 0.0635 m against
# 0.0782 / 0.0714 / 0.0650), yet its 100-300 m segments drift more. Session 11 ran 6 of the 8
# epochs before its machine went down (ema_val 0.0770 0.0720 0.0695 0.0691 0.0687 0.0690) and
# was not evaluated.
# On the fresh held-out logs of session 13 (configs/dataset/test_fresh.yaml) ema.pt gives 2.28 %
# (08 0.93 / 09 3.12 / 10 2.49) against the shipped model's 2.49 % (0.81 / 2.97 / 3.67).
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
  dir: runs/finetune-t-n2-convoy-all
  resume: false
  progress: false
seed: 19
init_from: runs/cnn-t-n2-fast-ema.pt
threads: 2
device: cpu
