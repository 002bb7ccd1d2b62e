# Stage after finetune_t_n2_more_worlds.yaml (session 16): its moving average trained on with
# 461 more drives through new worlds (configs/dataset/extra7_chunks.yaml, extra8_chunks.yaml),
# as 456 of them took the six 1000-scan logs from 2.06 to 1.79 %. In order:
#   (finetune_t_n2_more_worlds.yaml, then)
#   cnnslam dataset configs/dataset/extra7_chunks.yaml -o data/enc-extra7 --encoded 1.0
#   cnnslam dataset configs/dataset/extra8_chunks.yaml -o data/enc-extra8 --encoded 1.0
#   cnnslam train configs/train/finetune_t_n2_more_worlds2.yaml   # this
#   tools/eval_checkpoint.py runs/finetune-t-n2-more-worlds2/ema.pt --data data/sim-long \
#       data/sim-fresh --cache-dir data/cache-long data/cache-fresh   # ship if under 1.79 %
#   python tools/export_model.py runs/finetune-t-n2-more-worlds2/ema.pt cnnslam/weights/cnn_t.pt \
#       --half --recipe configs/train/finetune_t_n2_more_worlds2.yaml
# Shipped (session 17; cut off after epoch 2 by the end of session 16 and resumed with
# output.resume: true; 13 epochs of 200-410 s, 52 min): ema_val_t_err_m 0.0691 0.0660 0.0639
# 0.0655 0.0650 0.0642 0.0640 0.0646 0.0664 0.0657 0.0660 0.0662 0.0667. The export (float16)
# over the six 1000-scan logs 1.61 % (long 1.13 / 1.88 / 1.88, fresh 1.18 / 1.58 / 2.05) against
# the model before's 1.79 %; on the 300-scan logs 2.52 % against 2.34 % (10: 3.82 %).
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
         enc-fast/*.images.npy, enc-extra4/*.images.npy, enc-extra5/*.images.npy,
         enc-extra6/*.images.npy, enc-extra7/*.images.npy, enc-extra8/*.images.npy]
  val: [sim/08.mcap, sim/09.mcap, sim/10.mcap]
  cache_dir: data/cache
  augment_yaw_deg: 5.0
  augment_mirror_prob: 0.5
  augment_intensity_gain: 1.5
  augment_intensity_drop_prob: 0.1
  augment_world_scale: 1.15
optim:
  epochs: 13
  max_steps_per_epoch: 400
  max_minutes: 62      # a CPU budget (2 cores)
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
  dir: runs/finetune-t-n2-more-worlds2
  resume: false
  progress: false
seed: 29
init_from: runs/finetune-t-n2-more-worlds/ema.pt
threads: 2
device: cpu
