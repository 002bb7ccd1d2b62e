# The refining CNN-t trained on the first pass's own errors (session 32). The shipped refiner
# (refine_t_n2.yaml) learnt from Gaussian draws about the true motion and cut every test log's
# frame error by a fifth, but left each log's scale: where the first pass reads a stretch long,
# the refiner sees the frames warped by that estimate as aligned. Here the errors are the
# first pass's own (data.refine_first_pass, datasets.first_pass_errors) on drives through
# worlds neither network saw (extra13/14_chunks.yaml), plus smaller draws. In order:
#   cnnslam dataset configs/dataset/extra13_chunks.yaml -o data/enc-extra13 --encoded 1.0
#   cnnslam dataset configs/dataset/extra14_chunks.yaml -o data/enc-extra14 --encoded 1.0
#   cnnslam train configs/train/refine_t_n2_first.yaml
#   tools/eval_checkpoint.py cnnslam/weights/cnn_t.pt --refine runs/refine-t-n2-first/ema.pt \
#       --data data/sim-long data/sim-fresh --cache-dir data/cache-long data/cache-fresh
# Run in session 32: after epoch 1 (581 s) 1.35 % on the six 1000-scan logs, every log read
# short (path ratios 0.976-1.001); stopped for refine_t_n2_elev.yaml. The init is session 31's
# refiner: git show 8549ede:cnnslam/weights/cnn_t_refine.pt > runs/refine-t-n2-31.pt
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
  train: ["enc-extra13/*.images.npy", "enc-extra14/y0[0-6]*.images.npy"]
  val: ["enc-extra14/y07*.images.npy"]
  cache_dir: data/cache
  augment_yaw_deg: 5.0
  augment_mirror_prob: 0.5
  augment_intensity_gain: 1.5
  augment_intensity_drop_prob: 0.1
  augment_world_scale: 1.15
  refine_first_pass: cnnslam/weights/cnn_t.pt
  refine_sigma_m: [0.03, 0.015, 0.015]
  refine_rel: 0.02
optim:
  epochs: 5
  max_steps_per_epoch: 400
  max_minutes: 60      # a CPU budget (2 cores)
  batch_size: 32
  lr: 1.0e-4
  lr_schedule: cosine
  lr_min: 1.0e-5
  ema_decay: 0.998
  weight_decay: 1.0e-5
  loss: mse
  grad_clip: 10.0
  max_val_samples: 600
output:
  dir: runs/refine-t-n2-first
  resume: true
  progress: false
  keep_epochs: true
seed: 54
init_from: runs/refine-t-n2-31.pt
threads: 2
device: cpu
