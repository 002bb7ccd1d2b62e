# Stage after finetune_t_n2_fast_ema.yaml: the shipped CNN-t trained on with the whole world
# scaled about the sensor (data.augment_world_scale: heights and depths, and the translation
# with them, times a log-uniform factor in [1/1.15, 1.15]; encoding.scaled_world). Shown its
# test logs scaled by 0.9 or 1.1, the shipped model read only 50-60 % of the change in speed
# from the scans' geometry, the rest from what the scene looks like (its prior): the path
# ratio moved to 1.00-1.09 (x0.9) and 0.93-0.99 (x1.1) instead of staying at 1. The same
# scene at several speeds takes that prior away. In order:
#   git show 0eec2ad:cnnslam/weights/cnn_t.pt > runs/cnn-t-n2-fast-ema.pt   # the shipped model
#   (the five encoded sets of finetune_t_n2_fast_ema.yaml)
#   cnnslam train configs/train/finetune_t_n2_world.yaml   # this
#   python tools/export_model.py runs/finetune-t-n2-world/ema.pt cnnslam/weights/cnn_t.pt \
#       --half --recipe configs/train/finetune_t_n2_world.yaml
# The first half of the shipped recipe, alone not shipped (session 15, 9 epochs of 215-338 s,
# 40 min): ema_val_t_err_m 0.0778 0.0737 0.0717 0.0708 0.0712 0.0720 0.0723 0.0725 0.0727.
# ema.pt over the six 1000-scan logs 2.42 % (long 1.44 / 2.43 / 2.45, fresh 1.15 / 2.73 /
# 4.56) against 0eec2ad's 2.14 %, 3.23 % on the 300-scan logs against 2.38. It does read the
# scale from the geometry now (tools/eval_checkpoint.py --world-scale S, the six logs' path
# ratios): x0.9 0.983-1.060 and x1.1 0.979-1.044 against 0.988-1.062 unscaled, where 0eec2ad
# gives 1.002-1.089 and 0.926-0.994 (a 10 % change read as about 6 %). The logs' own biases
# stay (fresh 10 +6 %, long 09 and 10 +3 %): they come from the scenes, not a remembered speed.
network:
  kind: t
  n_previous: 2
  channels: [16, 32, 64]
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
         enc-fast/*.images.npy]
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
  max_minutes: 60      # a CPU budget (2 cores)
  batch_size: 32
  lr: 7.0e-5
  lr_schedule: cosine
  lr_min: 7.0e-6
  ema_decay: 0.998    # about the last 500 steps
  weight_decay: 1.0e-5
  loss: mse
  grad_clip: 10.0
  max_val_samples: 600
output:
  dir: runs/finetune-t-n2-world
  resume: false
  progress: false
seed: 17
init_from: runs/cnn-t-n2-fast-ema.pt
threads: 2
device: cpu
