# The 0.5 deg input (session 30). The encoding holds less of the translation than the points:
# small_gicp on one point per cell reads fresh 09 / long 09 / fresh 08 at 2.30 / 1.48 / 0.42 %
# from the 1 deg matrices and 2.21 / 1.41 / 0.23 % from 0.5 deg ones (session 21). Here the
# shipped model reads 0.5 deg frames (720 columns) through a first layer of width 6 and stride 2
# (network.column_stride: 2), grown so that it starts as the shipped model on the column means.
# It trains on the shipped model's fourteen 1 deg sets, read with each column repeated
# (data.upsample_coarse; on those the grown network is the shipped one), and on six of them
# rebuilt at 0.5 deg in float16 (listed twice: about half the draws), otherwise as the control
# (finetune_t_n2_again.yaml: 1.29 % on the six 1000-scan logs after 10 epochs). In order:
#   git show 4c220ec:cnnslam/weights/cnn_t.pt > runs/cnn-t-n2-4c220ec.pt   # the shipped model
#   tools/export_model.py runs/cnn-t-n2-4c220ec.pt runs/cnn-t-n2-s05-init.pt --column-stride 2
#   for s in extra3 extra6 extra extra5 extra7 extra8; do for i in 0 1; do
#     cnnslam dataset configs/dataset/${s}_chunks.yaml -o data/enc05-$s --encoded 0.5 --half \
#       --shard $i/2 & done; wait; done      # 7-10 min a set on 2 cores, 2.4-3.4 GB
#   cnnslam train configs/train/finetune_t_n2_fine05.yaml
#   tools/eval_checkpoint.py runs/finetune-t-n2-fine05/ema.pt --data data/sim-long \
#       data/sim-fresh --cache-dir data/cache-long data/cache-fresh
# Run in session 30 (10 epochs of 266-373 s, 50 min): the six logs after epochs 2/4/6/8/9/10
# read 2.49/1.54/1.46/1.36/1.37/1.35 % (the grown init 1.30, the control 1.96 after epoch 2,
# then 1.36/1.40/1.28/1.28/1.29); the fine split grew to 0.054 against the kernel's 4.35.
# Not shipped.
network:
  kind: t
  n_previous: 2
  channels: [16, 32, 64]
  extra_convs: 2
  mid_convs: 2
  column_stride: 2
  hidden: 128
  fc_rank: 48
  dropout: 0.0
  batch_norm: true
encoding:
  n_rings: null
  resolution_deg: 0.5
  height_norm_m: 3.0
  min_depth_m: 1.0
data:
  root: data
  train: [enc/*.images.npy, enc-extra/*.images.npy, enc-extra3/*.images.npy, enc-climb/*.images.npy,
         enc-fast/*.images.npy, enc-extra4/*.images.npy, enc-extra5/*.images.npy,
         enc-extra6/*.images.npy, enc-extra7/*.images.npy, enc-extra8/*.images.npy,
         enc-extra9/*.images.npy, enc-extra10/*.images.npy, enc-extra11/*.images.npy,
         enc-extra12/*.images.npy,
         enc05-extra3/*.images.npy, enc05-extra6/*.images.npy, enc05-extra/*.images.npy,
         enc05-extra5/*.images.npy, enc05-extra7/*.images.npy, enc05-extra8/*.images.npy,
         enc05-extra3/*.images.npy, enc05-extra6/*.images.npy, enc05-extra/*.images.npy,
         enc05-extra5/*.images.npy, enc05-extra7/*.images.npy, enc05-extra8/*.images.npy]
  upsample_coarse: true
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
  max_minutes: 70      # a CPU budget (2 cores)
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
  # At the control's rate the first kernel's fine split (the even columns less the odd) reached
  # 0.004 against the kernel's 4.07 in 1000 steps: the fine detail went unused.
  first_kernel_lr_scale: 10.0
output:
  dir: runs/finetune-t-n2-fine05
  resume: true       # a run stopped by a session's end goes on from last.pt
  progress: false
  keep_epochs: true  # ema-eN.pt after each epoch
seed: 47
init_from: runs/cnn-t-n2-s05-init.pt
threads: 2
device: cpu
