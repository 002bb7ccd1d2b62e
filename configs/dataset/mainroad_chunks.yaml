# Main-road speeds for CNN-t (session 27): random drives of drive_style "fast", 13-24 m/s
# (1.3-2.4 m a sweep), moving from the first sweep. The fourteen sets the shipped CNN-t was
# trained on hold 1.75 % of their steps at 1.5-1.8 m and 0.31 % at 1.8-2.1 m, and the model read
# the demo's 1.76-1.92 m steps 11-21 % short. 240 drives, 9,600 scans (about 2.5 GB):
#   cnnslam dataset configs/dataset/mainroad_chunks.yaml -o data/enc-mainroad --encoded 1.0 [--shard 0/2]
defaults:
  sensor: hdl64e
  moving_objects: true
  split: train
  drive_style: fast
chunks:
  - {prefix: mr, seconds: 4.0, count: 120, seed: 300000, worlds: [highway, country, urban]}
  - {prefix: mrt, seconds: 4.0, count: 120, seed: 301000, worlds: [country, urban, highway], mount_tilt_deg: 4.0}
