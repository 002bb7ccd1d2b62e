# The two gains of the seven-set stages together, on all fourteen sets (session 23). On
# extra6-extra12 alone, from the shipped model, the loss per metre driven
# (finetune_t_n2_deep2_dist.yaml, optim.distance_weight_m 0.2) read the six 1000-scan logs at
# 1.53 % and two residual convolutions at 16 x 90 x 32 (finetune_t_n2_deep2_mid2.yaml,
# network.mid_convs 2) at 1.52 %, against 1.72 % for their control
# (finetune_t_n2_deep2_7sets.yaml); half the data costs a third of a point, so both go on the
# fourteen sets the shipped model was trained on, with its schedule and budget. In order:
#   git show e33c6ea:cnnslam/weights/cnn_t.pt > runs/cnn-t-n2-e33c6ea.pt   # the model before
#   python tools/export_model.py runs/cnn-t-n2-e33c6ea.pt runs/cnn-t-n2-deep2-mid2-init.pt \
#       --mid-convs 2
#   cnnslam train configs/train/finetune_t_n2_deep2_dist_mid2.yaml   # this
#   tools/eval_checkpoint.py runs/finetune-t-n2-deep2-dist-mid2/ema.pt --data data/sim-long \
#       data/sim-fresh --cache-dir data/cache-long data/cache-fresh
# Run in session 26 (43 min; the seven older sets rebuilt first, 60 min on two lanes) and
# shipped: the six 1000-scan logs after epochs 3-10 read 1.43 1.35 1.33 1.42 1.37 1.31 1.29
# 1.29 %, the float16 export 1.30 % (long 1.10 / 1.50 / 0.89, fresh 1.20 / 1.32 / 1.84) against
# 1.37 % for finetune_t_n2_deep2.yaml; the 300-scan logs 1.68 % against 1.72.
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
  dir: runs/finetune-t-n2-deep2-dist-mid2
  resume: true       # a run stopped by a session's end goes on from last.pt
  progress: false
  keep_epochs: true  # ema-eN.pt after each epoch
seed: 47
init_from: runs/cnn-t-n2-deep2-mid2-init.pt
threads: 2
device: cpu
