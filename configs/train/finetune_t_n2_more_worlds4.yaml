# Stage after finetune_t_n2_more_worlds3.yaml (session 17, trained, not shipped): its
# moving average trained on with 458 more drives through new worlds
# (configs/dataset/extra11_chunks.yaml, extra12_chunks.yaml), as each set of new worlds so far
# lowered the held-out error (2.06 -> 1.79 -> 1.61 -> 1.47 % over the six 1000-scan logs). In order:
#   (finetune_t_n2_more_worlds3.yaml, then)
#   cnnslam dataset configs/dataset/extra11_chunks.yaml -o data/enc-extra11 --encoded 1.0
#   cnnslam dataset configs/dataset/extra12_chunks.yaml -o data/enc-extra12 --encoded 1.0
#   cnnslam train configs/train/finetune_t_n2_more_worlds4.yaml   # this
#   tools/eval_checkpoint.py runs/finetune-t-n2-more-worlds4/ema.pt --data data/sim-long \
#       data/sim-fresh --cache-dir data/cache-long data/cache-fresh   # ship if under 1.47 %
# Session 17 (10 epochs, 36 min): ema_val_t_err_m 0.0679 0.0636 0.0625 0.0626 0.0621 0.0618
# 0.0616 0.0621 ...; its float32 ema.pt over the six 1000-scan logs 1.56 % (long 1.13 / 1.73 /
# 1.01, fresh 1.01 / 2.11 / 2.28) against 1.45 % for the shipped stage's float32 ema.pt. The
# float16 export and the 300-scan logs are not yet run.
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
         enc-extra6/*.images.npy, enc-extra7/*.images.npy, enc-extra8/*.images.npy,
         enc-extra9/*.images.npy, enc-extra10/*.images.npy, enc-extra11/*.images.npy,
         enc-extra12/*.images.npy]
  val: [sim/08.mcap, sim/09.mcap, sim/10.mcap]
  cache_dir: data/cache
  augment_yaw_deg: 5.0
  augment_mirror_prob: 0.5
  augment_intensity_gain: 1.5
  augment_intensity_drop_prob: 0.1
  augment_world_scale: 1.15
optim:
  epochs: 10
  max_steps_per_epoch: 400
  max_minutes: 45      # a CPU budget (2 cores)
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
  dir: runs/finetune-t-n2-more-worlds4
  resume: false
  progress: false
seed: 37
init_from: runs/finetune-t-n2-more-worlds3/ema.pt
threads: 2
device: cpu
