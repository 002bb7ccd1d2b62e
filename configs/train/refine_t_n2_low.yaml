# The refining CNN-t trained on at a tenth of the rate (session 31): does the scale it reads
# settle between epochs? From refine_t_n2.yaml's moving average. In order:
#   cnnslam train configs/train/refine_t_n2.yaml       # the stage before
#   cnnslam train configs/train/refine_t_n2_low.yaml   # this
# Run in session 31 (4 epochs of 324-405 s, 24 min): the six logs, the shipped CNN-t refined by
# the moving average after epochs 2 and 4, 1.12 and 1.18 % (float32; the stage before 1.20,
# its float16 export, shipped, 1.22); frame error 0.039-0.046 m against 0.040-0.047. Closer than
# the float16 rounding moves this figure: not shipped.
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
  epochs: 4
  max_steps_per_epoch: 400
  max_minutes: 32      # a CPU budget (2 cores)
  batch_size: 32
  lr: 3.0e-5
  lr_schedule: cosine
  lr_min: 3.0e-6
  ema_decay: 0.998    # about the last 500 steps
  weight_decay: 1.0e-5
  loss: mse
  grad_clip: 10.0
  max_val_samples: 600
output:
  dir: runs/refine-t-n2-low
  resume: true
  progress: false
  keep_epochs: true  # ema-eN.pt after each epoch
seed: 59
init_from: runs/refine-t-n2/ema.pt
threads: 2
device: cpu
