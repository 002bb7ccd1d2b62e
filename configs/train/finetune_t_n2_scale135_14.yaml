# The world scaled by up to 1.35 instead of 1.15 (session 27), on the fourteen sets from the
# shipped model, against its control finetune_t_n2_again.yaml. finetune_t_n2_mainroad.yaml showed
# the network's speed reading moving with the speeds it is trained on; a world scaled about the
# sensor shows a scene at another speed, so the wider the scales, the less the look of a scene
# tells its speed. On the seven newest sets (session 20, finetune_t_n2_deep2_scale135.yaml) it
# read the six logs at 1.57 % against 1.72 for the same stage at 1.15 (session 21). In order:
#   git show 4c220ec:cnnslam/weights/cnn_t.pt > runs/cnn-t-n2-4c220ec.pt   # the model before
#   cnnslam train configs/train/finetune_t_n2_scale135_14.yaml   # this
#   tools/eval_checkpoint.py runs/finetune-t-n2-scale135-14/ema.pt --data data/sim-long \
#       data/sim-fresh --cache-dir data/cache-long data/cache-fresh
# Run in session 27 (42 min): the six logs after epochs 6/8/9/10 read 1.55/1.36/1.31/1.32 %
# (long 1.24 / 1.67 / 0.98, fresh 1.33 / 1.26 / 1.39) against 1.28/1.28/1.29 for its control;
# test_speed.yaml's logs 4.47 % (control 4.53), 0.973 at 1.8-2.1 m. Not shipped: on fourteen
# sets the wider scales neither lower the error nor change the speed reading.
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
         enc-extra12/*.images.npy]
  val: [sim/08.mcap, sim/09.mcap, sim/10.mcap]
  cache_dir: data/cache
  augment_yaw_deg: 5.0
  augment_mirror_prob: 0.5
  augment_intensity_gain: 1.5
  augment_intensity_drop_prob: 0.1
  augment_world_scale: 1.35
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
  dir: runs/finetune-t-n2-scale135-14
  resume: true       # a run stopped by a session's end goes on from last.pt
  progress: false
  keep_epochs: true  # ema-eN.pt after each epoch
seed: 47
init_from: runs/cnn-t-n2-4c220ec.pt
threads: 2
device: cpu
