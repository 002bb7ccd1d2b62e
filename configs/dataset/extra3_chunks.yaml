# More scenes for CNN-t: pieces of the real KITTI 00-07 trajectories (their speeds and turns)
# through new worlds, half of them with a tilted mount. The shipped CNN-t erred 0.058 m a frame
# on its own training drives and 0.097 m on the test logs: it had learnt its scenes more than
# the motion, and more distinct scenes are the cure. 234 drives, 9,360 scans (2.5 GB):
#   cnnslam dataset configs/dataset/extra3_chunks.yaml -o data/enc-extra3 --encoded 1.0 [--shard 0/2]
root: ../../../shared/data/kitti_odometry/poses
defaults:
  sensor: hdl64e
  moving_objects: true
  split: train
chunks:
  - {prefix: s00, trajectory: 00.txt, chunk_scans: 40, every_scans: 70, seed: 80000, worlds: [urban, country, urban, highway]}
  - {prefix: s01, trajectory: 01.txt, chunk_scans: 40, every_scans: 70, seed: 81000, worlds: [highway, country], mount_tilt_deg: 4.0}
  - {prefix: s02, trajectory: 02.txt, chunk_scans: 40, every_scans: 70, seed: 82000, worlds: [country, urban, highway, urban], mount_tilt_deg: 4.0}
  - {prefix: s03, trajectory: 03.txt, chunk_scans: 40, every_scans: 70, seed: 83000, worlds: [urban, country]}
  - {prefix: s04, trajectory: 04.txt, chunk_scans: 40, every_scans: 70, seed: 84000, worlds: [country, highway], mount_tilt_deg: 4.0}
  - {prefix: s05, trajectory: 05.txt, chunk_scans: 40, every_scans: 70, seed: 85000, worlds: [urban, country, urban]}
  - {prefix: s06, trajectory: 06.txt, chunk_scans: 40, every_scans: 70, seed: 86000, worlds: [urban, highway], mount_tilt_deg: 4.0}
  - {prefix: s07, trajectory: 07.txt, chunk_scans: 40, every_scans: 70, seed: 87000, worlds: [country, urban]}
