# The control for the stages trained on the seven newest sets only (session 21). Session 20's
# two stages (finetune_t_n2_deep2_depth.yaml 1.69 %, finetune_t_n2_deep2_scale135.yaml 1.57 %)
# went on from the shipped model with extra6-extra12 alone, half of the fourteen sets it was
# trained on; this run changes nothing else (world scale 1.15 as shipped), so it tells what the
# data alone does to the six 1000-scan logs. Run beside finetune_t_n2_deep2_dist.yaml, one
# thread each. In order:
#   cnnslam train configs/train/finetune_t_n2_deep2_7sets.yaml   # this
#   tools/eval_checkpoint.py runs/finetune-t-n2-deep2-7sets/ema.pt --data data/sim-long \
#       data/sim-fresh --cache-dir data/cache-long data/cache-fresh
# Run (session 21, 9 epochs of 445-692 s on one thread, 92 min): ema_val_t_err_m 0.0696 0.0613
# 0.0604 0.0616 0.0624 0.0638 0.0641 0.0634 0.0634 (the shipped model 0.0606). Its ema.pt over the
# six 1000-scan logs 1.72 % (long 1.47 / 1.90 / 1.22, fresh 1.84 / 2.25 / 1.44) against the
# shipped 1.37 %: half the data costs a third of a point, so stages on these sets compare with
# this, not with the shipped model.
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
  max_minutes: 100     # a CPU budget (1 core: two runs side by side)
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
  dir: runs/finetune-t-n2-deep2-7sets
  resume: false
  progress: false
seed: 46
init_from: cnnslam/weights/cnn_t.pt
threads: 1
device: cpu
