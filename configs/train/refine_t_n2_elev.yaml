# The refining CNN-t of refine_t_n2_first.yaml with the older frames warped by elevation
# (data.refine_warp: elevation, Encoder.warp): each moved cell goes to the ring that looks at
# its new elevation, as the sensor at the new pose would see it, instead of keeping its ring.
# A ground ring seen 1 m nearer then reads as the lower ring it is in the current frame: on
# long 10, an older frame warped by the true motion differs from the current one by 0.033 in
# log depth a cell, against 0.088 keeping the rings and 0.056 not warped at all
# (runs/warp_elev.py, session 32). Same data and draws as refine_t_n2_first.yaml; a higher
# rate, since what an aligned pair looks like changes. In order:
#   cnnslam train configs/train/refine_t_n2_elev.yaml
#   tools/eval_checkpoint.py cnnslam/weights/cnn_t.pt --refine runs/refine-t-n2-elev/ema.pt \
#       --data data/sim-long data/sim-fresh --cache-dir data/cache-long data/cache-fresh
# Run in session 32 (5 epochs of 651-1008 s, 66 min with evaluations beside it; first-pass
# errors 336 s): the moving average after epoch 2 1.24 %, after 4 0.78 % (float32); the float16
# export 0.69 % pooled on the six 1000-scan logs (long 0.71 / 0.86 / 0.57, fresh 0.66 / 0.69 /
# 0.62), frame error 0.027-0.036 m. Shipped as cnnslam/weights/cnn_t_refine.pt. The init is
# session 31's refiner: git show 8549ede:cnnslam/weights/cnn_t_refine.pt > runs/refine-t-n2-31.pt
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
  refine_warp: elevation
optim:
  epochs: 5
  max_steps_per_epoch: 400
  max_minutes: 60      # a CPU budget (2 cores)
  batch_size: 32
  lr: 2.0e-4
  lr_schedule: cosine
  lr_min: 1.0e-5
  ema_decay: 0.998
  weight_decay: 1.0e-5
  loss: mse
  grad_clip: 10.0
  max_val_samples: 600
output:
  dir: runs/refine-t-n2-elev
  resume: true
  progress: false
  keep_epochs: true
seed: 55
init_from: runs/refine-t-n2-31.pt
threads: 2
device: cpu
