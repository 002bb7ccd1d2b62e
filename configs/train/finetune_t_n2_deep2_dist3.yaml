# An ingredient for a weight average (session 22). A fine-tune of the shipped model moves it
# within one basin of the loss, so the mean of the two networks' weights is a network of its own
# (a "model soup"), and it can err less than either. This run: the loss per metre driven
# (finetune_t_n2_deep2_dist.yaml) from the shipped model on the three sets this session could
# simulate (extra6-extra8; the checkout lost data/), 6 epochs on 2 threads. In order:
#   cnnslam train configs/train/finetune_t_n2_deep2_dist3.yaml   # this
#   tools/eval_checkpoint.py runs/finetune-t-n2-deep2-dist3/ema.pt --data data/sim-long \
#       data/sim-fresh --cache-dir data/cache-long data/cache-fresh
#   tools/average_weights.py cnnslam/weights/cnn_t.pt runs/finetune-t-n2-deep2-dist3/ema.pt \
#       -o runs/soup.pt --weights 3 1          # then eval_checkpoint.py runs/soup.pt as above
# Tried (session 22, 6 epochs of 240-420 s, 31 min; ema.pt copied after each): ema_val_t_err_m
# 0.0637 0.0595 0.0595 0.0600 0.0600 0.0601. Its moving average after epochs 1, 3, 4, 5, 6 over
# the six 1000-scan logs 2.57, 1.52, 1.56, 1.55, 1.59 %; averaged with the shipped model
# (estimates) 1.64, 1.38, 1.40, 1.41, 1.43 %, (weights) epoch 6 1.46 %, a quarter of epoch 6
# 1.40 %. Not shipped: none beats 1.37 %.
network:
  kind: t
  n_previous: 2
  channels: [16, 32, 64]
  extra_convs: 2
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
  train: [enc-extra6/*.images.npy, enc-extra7/*.images.npy, enc-extra8/*.images.npy]
  val: [sim/08.mcap, sim/09.mcap, sim/10.mcap]
  cache_dir: data/cache
  augment_yaw_deg: 5.0
  augment_mirror_prob: 0.5
  augment_intensity_gain: 1.5
  augment_intensity_drop_prob: 0.1
  augment_world_scale: 1.15
optim:
  epochs: 6
  max_steps_per_epoch: 400
  max_minutes: 40      # a CPU budget (2 cores)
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
  dir: runs/finetune-t-n2-deep2-dist3
  resume: false
  progress: false
seed: 46
init_from: cnnslam/weights/cnn_t.pt
threads: 2
device: cpu
