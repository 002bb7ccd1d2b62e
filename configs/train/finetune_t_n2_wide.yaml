# The shipped network widened (session 28): the first two convolutions 24 and 48 channels wide
# instead of 16 and 32, the last (the paper's 45 x 8 x 64 output) and the head unchanged. Every
# stage so far errs on its own training drives about as on new ones (session 16), and depth
# helped once (session 18) and at 16 x 90 (session 26): the first layer, the one place a pair is
# compared at full resolution, is the narrowest. Net2WiderNet copies (OdometryNet.widened) start
# it at the shipped model's outputs; otherwise the shipped recipe on the same fourteen sets, to
# be read against finetune_t_n2_again.yaml (1.29 %). A step costs 1.3 times the shipped one's.
#   git show 4c220ec:cnnslam/weights/cnn_t.pt > runs/cnn-t-n2-4c220ec.pt   # the model before
#   tools/export_model.py runs/cnn-t-n2-4c220ec.pt runs/cnn-t-n2-wide-init.pt --widths 24 48 64
#   cnnslam train configs/train/finetune_t_n2_wide.yaml   # this
#   tools/eval_checkpoint.py runs/finetune-t-n2-wide/ema.pt --data data/sim-long \
#       data/sim-fresh --cache-dir data/cache-long data/cache-fresh
# Run in session 28 (10 epochs of 375-460 s, 66 min): the six logs after epochs 4/6/8/9/10 read
# 1.35/1.39/1.30/1.27/1.29 % (the control 1.36/1.40/1.28/1.28/1.29; e10 long 1.09/1.43/0.92,
# fresh 1.20/1.39/1.70), moving-average validation 0.0585-0.0590 m from epoch 3 as the
# control's. The width changes nothing measurable; not shipped.
network:
  kind: t
  n_previous: 2
  channels: [24, 48, 64]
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
  max_minutes: 75      # a CPU budget (2 cores)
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
  dir: runs/finetune-t-n2-wide
  resume: true       # a run stopped by a session's end goes on from last.pt
  progress: false
  keep_epochs: true  # ema-eN.pt after each epoch
seed: 47
init_from: runs/cnn-t-n2-wide-init.pt
threads: 2
device: cpu
