# The shipped CNN-t's recipe (finetune_t_n2_deep2_dist_mid2.yaml) from the shipped model, with
# the main-road drives added (session 27): the model read the demo's 16-19 m/s steps 5-21 %
# short, and the fourteen sets hold 2 % of their steps at 1.5-2.1 m. mainroad_chunks.yaml adds
# 9,600 sweeps at 1.3-2.4 m. Judged on the six 1000-scan logs and on test_speed.yaml's logs
# (--by-speed). In order:
#   git show 4c220ec:cnnslam/weights/cnn_t.pt > runs/cnn-t-n2-4c220ec.pt   # the model before
#   cnnslam dataset configs/dataset/mainroad_chunks.yaml -o data/enc-mainroad --encoded 1.0
#   cnnslam train configs/train/finetune_t_n2_mainroad.yaml   # this
#   tools/eval_checkpoint.py runs/finetune-t-n2-mainroad/ema.pt --data data/sim-long \
#       data/sim-fresh --cache-dir data/cache-long data/cache-fresh
#   tools/eval_checkpoint.py runs/finetune-t-n2-mainroad/ema.pt --data data/sim-speed \
#       --cache-dir data/cache-speed --sequences s1 s2 s3 demo --by-speed
# Run in session 27 (41 min) and not shipped: the six logs after epochs 4/6/8/9/10 read
# 1.46/1.39/1.40/1.37/1.38 % against 1.30 for the shipped model. The speed logs' steps of
# 1.5-2.1 m went from 0.98/0.97 of the true to 1.035/1.04 and every log moved alike (s1
# 1.02 -> 1.10, s2 0.94 -> 1.00, the demo 0.80 -> 0.87 at 1.8-2.1 m): the new drives shift the
# network's speed prior rather than fill a hole. One speed reads 0.80-1.02 across the logs: the
# demo's short last 2 s are its scene more than its speed.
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
         enc-extra12/*.images.npy, enc-mainroad/*.images.npy]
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
  dir: runs/finetune-t-n2-mainroad
  resume: true       # a run stopped by a session's end goes on from last.pt
  progress: false
  keep_epochs: true  # ema-eN.pt after each epoch
seed: 47
init_from: runs/cnn-t-n2-4c220ec.pt
threads: 2
device: cpu
