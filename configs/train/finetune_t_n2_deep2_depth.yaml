# The depth itself as an input (session 20). The encoding's log depth (Sec. III-A) makes a
# forward step show as a depth change divided by the depth, so reading a translation from a
# pair means multiplying by the depth, a product the ReLU network only approximates, and
# approximates differently for near and far scenes: the scale errors that follow each log's
# scenes (weights README, sessions 13-19). With network.linear_depth_m the first layer also
# reads the depth itself, min(d - 1 m, 50 m) in metres, derived inside the network from the log
# depth (the encoding, caches and streaming are unchanged), and with linear_depth_xy as x and y
# along each cell's bearing, in which a forward step changes x by the same amount for whatever
# lies ahead or behind: linear in the pair. Its kernel starts at zero, so training begins from
# the shipped model's outputs. The seven newest sets and the schedule of
# finetune_t_n2_deep2_mid2.yaml, so the two compare. In order:
#   python tools/export_model.py cnnslam/weights/cnn_t.pt runs/cnn-t-n2-deep2-xy50-init.pt \
#       --linear-depth 50 --depth-xy
#   cnnslam train configs/train/finetune_t_n2_deep2_depth.yaml   # this
#   tools/eval_checkpoint.py runs/finetune-t-n2-deep2-depth/ema.pt --data data/sim-long \
#       data/sim-fresh --cache-dir data/cache-long data/cache-fresh
# Two first tries were stopped after one epoch. The depth alone in tens of metres: its new
# kernel grew to 1/150 of the log depth's (mean |w| 0.0007 against 0.11), so the channel is now
# in metres. Then x and y in metres as two more inputs of the first layer: the kernels grew to
# 0.0004, and mostly alike for both frames of a pair (mean |W_a + W_b| / 2 0.00034 against
# |W_a - W_b| / 2 0.00006), so they read where things are, not how they moved. So the depth
# kernel is now one K, applied as K to the current frame and -K to the older one (the pair's
# depth difference, CnnPart.depth_kernel), trained at 20 times the rate
# (optim.depth_kernel_lr_scale).
# Tried (session 20, 9 epochs of 248-265 s, 40 min): ema_val_t_err_m 0.0702 0.0632 0.0612 0.0611
# 0.0611 0.0609 0.0612 0.0611 0.0612; the depth kernel's mean |K| 0.009 after the first epoch
# (the log depth's kernel 0.11, for inputs a tenth as large), so the network reads it. The
# float16 export over the six 1000-scan logs 1.69 % (long 1.24 / 1.91 / 1.20, fresh 1.46 / 2.33 /
# 1.79; path ratios 0.991 / 1.006 / 1.005, 0.988 / 0.976 / 1.015) against 1.37 % for the shipped
# model (1.001 / 1.013 / 1.015, 1.001 / 0.982 / 1.024): every log about 1 % shorter, the spread
# between the logs the same. 300-scan logs 1.87 % against 1.72; the real KITTI pair 0.51 m
# forward of 0.86 (shipped 0.49). Not shipped.
network:
  kind: t
  n_previous: 2
  channels: [16, 32, 64]
  extra_convs: 2
  linear_depth_m: 50.0
  linear_depth_xy: true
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
  depth_kernel_lr_scale: 20.0
  grad_clip: 10.0
  max_val_samples: 600
output:
  dir: runs/finetune-t-n2-deep2-depth-xy
  resume: false
  progress: false
seed: 44
init_from: runs/cnn-t-n2-deep2-xy50-init.pt
threads: 2
device: cpu
