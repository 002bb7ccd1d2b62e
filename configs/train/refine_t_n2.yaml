# The refining CNN-t (session 31): the shipped network trained on to read the motion that is
# left once the older frames are warped into the current one by an estimate (datasets.Refine,
# Encoder.warp). Each logged scale error of the first pass (0.985-1.026 on the six 1000-scan
# logs, sessions 19-30) is then a small motion the network reads again, instead of a bias that
# sums over the drive. In order:
#   git show 4c220ec:cnnslam/weights/cnn_t.pt > runs/cnn-t-n2-4c220ec.pt   # the shipped model
#   cnnslam train configs/train/refine_t_n2.yaml                             # this
#   tools/eval_checkpoint.py cnnslam/weights/cnn_t.pt --refine runs/refine-t-n2/ema.pt \
#       --data data/sim-long data/sim-fresh --cache-dir data/cache-long data/cache-fresh
# Run in session 31 (10 epochs of 356-628 s, 76 min, evaluations beside it): the six logs, the
# shipped CNN-t refined by the moving average after epochs 4-10, 1.60/1.19/1.09/1.20/1.28/1.30/
# 1.20 % (unrefined 1.30), the float16 export 1.22 %; frame error 0.040-0.047 m against
# 0.050-0.058. The 300-scan logs 1.21 % (1.68). Shipped as cnnslam/weights/cnn_t_refine.pt.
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
  # The first pass errs 0.05-0.06 m a step on the test logs, mostly forward, and reads whole
  # stretches up to 8 % long or short.
  refine_sigma_m: [0.06, 0.03, 0.03]
  refine_rel: 0.05
optim:
  epochs: 10
  max_steps_per_epoch: 400
  max_minutes: 70      # a CPU budget (2 cores)
  batch_size: 32
  lr: 3.0e-4
  lr_schedule: cosine
  lr_min: 1.0e-5
  ema_decay: 0.998    # about the last 500 steps
  weight_decay: 1.0e-5
  loss: mse
  grad_clip: 10.0
  max_val_samples: 600
output:
  dir: runs/refine-t-n2
  resume: true
  progress: false
  keep_epochs: true  # ema-eN.pt after each epoch
seed: 53
init_from: runs/cnn-t-n2-4c220ec.pt
threads: 2
device: cpu
