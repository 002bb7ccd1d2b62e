# The two gains of the seven-set stages together (session 23). From the shipped model on
# extra6-extra12 alone, the loss per metre driven (finetune_t_n2_deep2_dist.yaml,
# optim.distance_weight_m 0.2) read the six 1000-scan logs at 1.53 % and two residual
# convolutions at 16 x 90 x 32 (finetune_t_n2_deep2_mid2.yaml, network.mid_convs 2) at 1.52 %,
# against 1.72 % for their control (finetune_t_n2_deep2_7sets.yaml). This run has both, on the
# same sets and schedule, so the four compare; whether they add decides the stage on all
# fourteen sets (finetune_t_n2_deep2_dist_mid2.yaml). In order:
#   git show e33c6ea:cnnslam/weights/cnn_t.pt > runs/cnn-t-n2-e33c6ea.pt   # the model before
#   python tools/export_model.py runs/cnn-t-n2-e33c6ea.pt runs/cnn-t-n2-deep2-mid2-init.pt \
#       --mid-convs 2
#   cnnslam train configs/train/finetune_t_n2_deep2_dist_mid2_7sets.yaml   # this
#   tools/eval_checkpoint.py runs/finetune-t-n2-deep2-dist-mid2-7sets/ema.pt --data data/sim-long \
#       data/sim-fresh --cache-dir data/cache-long data/cache-fresh
# Ran in session 25 (60,914 samples, 9 epochs of 200-370 s, 37 min on 2 threads): the six logs
# after epochs 1-9 (ema-eN.pt) 2.25 1.63 1.62 1.50 1.47 1.42 1.40 1.40 1.53 %; moving-average
# validation 0.0624 0.0604 0.0596 0.0585 0.0585 0.0591 0.0595 0.0590 0.0596 m. Epochs 6-8 read
# 1.40-1.42 against the loss per metre's 1.49 (epoch 4) and 1.53 (end) alone: the two gains
# partly add, but one epoch moves the figure by up to 0.13 point, as much as the gap between
# the stages, so each is best judged over several epochs (the mean of the weights after epochs
# 6-9, tools/average_weights.py: 1.42 %). Not shipped (above 1.37 %).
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
  train: [enc-extra6/*.images.npy, enc-extra7/*.images.npy, enc-extra8/*.images.npy,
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
  epochs: 9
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
  dir: runs/finetune-t-n2-deep2-dist-mid2-7sets
  resume: true       # a run stopped by a session's end goes on from last.pt
  progress: false
  keep_epochs: true  # ema-eN.pt after each epoch
seed: 47
init_from: runs/cnn-t-n2-deep2-mid2-init.pt
threads: 2
device: cpu
