# The shipped network grown to N = 3 previous frames (session 28; the paper's error falls with N,
# Table I, and its 1.02 % is N = 5). Session 8 tried N = 3 on a far weaker model (4.81 %) and lost
# 0.2 point in 10 x 400 batches; the shipped model, deeper and on fourteen sets, had not been
# tried. The new pair's FC columns start at zero (OdometryNet.with_previous), so training starts
# from the shipped outputs; otherwise the shipped recipe on the same fourteen sets, but 320
# batches an epoch (a step costs 1.5 times an N = 2 one), to be read against
# finetune_t_n2_again.yaml (1.29 %). In order:
#   git show 4c220ec:cnnslam/weights/cnn_t.pt > runs/cnn-t-n2-4c220ec.pt   # the model before
#   tools/export_model.py runs/cnn-t-n2-4c220ec.pt runs/cnn-t-n3-deep-init.pt --n-previous 3
#   cnnslam train configs/train/finetune_t_n3_deep.yaml   # this
#   tools/eval_checkpoint.py runs/finetune-t-n3-deep/ema.pt --data data/sim-long \
#       data/sim-fresh --cache-dir data/cache-long data/cache-fresh
# Run in session 28 (10 epochs of 270-294 s, 47 min): the six logs after epochs 4/6/8/9/10 read
# 1.58/1.74/1.49/1.43/1.42 % (e10 long 1.33/1.66/0.74, fresh 1.03/1.93/1.69) against the
# control's 1.36/1.40/1.28/1.28/1.29, though the moving average's validation frame error was the
# lowest of any stage (0.0577 m at e10; control 0.0594) and the frame error fell on four of the
# six logs (fresh 08 0.047 m against 0.050). The third pair lowers the noise of a step, not the
# scale each log is read at (fresh 09 0.978 of its path, control 0.987). Not shipped.
network:
  kind: t
  n_previous: 3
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
optim:
  epochs: 10
  max_steps_per_epoch: 320
  max_minutes: 62      # a CPU budget (2 cores)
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
  dir: runs/finetune-t-n3-deep
  resume: true       # a run stopped by a session's end goes on from last.pt
  progress: false
  keep_epochs: true  # ema-eN.pt after each epoch
seed: 47
init_from: runs/cnn-t-n3-deep-init.pt
threads: 2
device: cpu
