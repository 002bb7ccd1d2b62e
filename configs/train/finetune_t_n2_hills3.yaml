# More of the hills (session 29): finetune_t_n2_hills.yaml with hills_chunks.yaml's drives listed
# three times (a pattern listed again adds its drives again), so they are about 22 % of the draws
# instead of 8 %. That stage read fresh 10's slow climb 13.3 % long instead of 17.3. In order:
#   git show 4c220ec:cnnslam/weights/cnn_t.pt > runs/cnn-t-n2-4c220ec.pt   # the model before
#   cnnslam dataset configs/dataset/hills_chunks.yaml -o data/enc-hills --encoded 1.0
#   cnnslam train configs/train/finetune_t_n2_hills3.yaml   # this
#   tools/eval_checkpoint.py runs/finetune-t-n2-hills3/ema-eN.pt --data data/sim-long \
#       data/sim-fresh --cache-dir data/cache-long data/cache-fresh
# Run in session 29 (41 min): the six logs after epochs 4/6/8/9/10 read 1.37/1.43/1.40/1.53/
# 1.52 % (the control 1.36/1.40/1.28/1.28/1.29, the hills once 1.42/1.38/1.34/1.30/1.38); fresh
# 10's slow climb 13.2 % long, as with the hills once, and the rest of fresh 10 longer (path
# 1.0306, t_err 2.43 %). Not shipped.
network:
  kind: t
  n_previous: 2
  channels: [16, 32, 64]
  extra_convs: 2
  mid_convs: 2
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
         enc-extra12/*.images.npy, enc-hills/*.images.npy,
         enc-hills/*.images.npy, enc-hills/*.images.npy]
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
  max_minutes: 55      # a CPU budget (2 cores)
  batch_size: 32
  lr: 7.0e-5
  lr_schedule: cosine
  lr_min: 7.0e-6
  ema_decay: 0.998    # about the last 500 steps
  weight_decay: 1.0e-5
  loss: mse
  distance_weight_m: 0.2
  grad_clip: 10.0
  max_val_samples: 600
output:
  dir: runs/finetune-t-n2-hills3
  resume: true       # a run stopped by a session's end goes on from last.pt
  progress: false
  keep_epochs: true  # ema-eN.pt after each epoch
seed: 61
init_from: runs/cnn-t-n2-4c220ec.pt
threads: 2
device: cpu
