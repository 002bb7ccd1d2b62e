# More scenes for CNN-t (session 15): pieces of the real KITTI 00-07 trajectories (their speeds
# and turns) through 234 worlds no other set drives (seeds 140000-147000), country worlds the
# most, half of them with a tilted mount. With the world scaled in training the shipped CNN-t
# follows the geometry's scale (encoding.scaled_world), but each held-out log is still read a
# few per cent long or short as its scenes go (fresh 10 +5 %, fresh 09 -2 %): distinct scenes
# are what a network learns the geometry from, not the places. 9,360 scans (2.5 GB):
#   cnnslam dataset configs/dataset/extra4_chunks.yaml -o data/enc-extra4 --encoded 1.0 [--shard 0/2]
root: ../../../shared/data/kitti_odometry/poses
defaults:
  sensor: hdl64e
  moving_objects: true
  split: train
chunks:
  - {prefix: e00, trajectory: 00.txt, chunk_scans: 40, every_scans: 70, seed: 140000, worlds: [country, urban, country, highway]}
  - {prefix: e01, trajectory: 01.txt, chunk_scans: 40, every_scans: 70, seed: 141000, worlds: [country, highway], mount_tilt_deg: 4.0}
  - {prefix: e02, trajectory: 02.txt, chunk_scans: 40, every_scans: 70, seed: 142000, worlds: [country, urban, country], mount_tilt_deg: 4.0}
  - {prefix: e03, trajectory: 03.txt, chunk_scans: 40, every_scans: 70, seed: 143000, worlds: [country, urban]}
  - {prefix: e04, trajectory: 04.txt, chunk_scans: 40, every_scans: 70, seed: 144000, worlds: [country, highway], mount_tilt_deg: 4.0}
  - {prefix: e05, trajectory: 05.txt, chunk_scans: 40, every_scans: 70, seed: 145000, worlds: [urban, country, country]}
  - {prefix: e06, trajectory: 06.txt, chunk_scans: 40, every_scans: 70, seed: 146000, worlds: [country, highway, urban], mount_tilt_deg: 4.0}
  - {prefix: e07, trajectory: 07.txt, chunk_scans: 40, every_scans: 70, seed: 147000, worlds: [country, urban]}
