# More country scenes for CNN-t: pieces of the real KITTI 00-07 trajectories (their speeds and
# turns) through new country worlds (a narrow road, few structures near it), half with a tilted
# mount. The shipped CNN-t's worst held-out logs are its country ones (fresh 09 2.97 %, 10 3.67 %
# against urban 08's 0.81 %), with or without traffic (fresh logs without it: 3.08 / 3.63 /
# 0.80 %), so the scenes, not the cars, mislead it there. 113 drives, 4,520 scans (2 x 4 min 45 s):
#   cnnslam dataset configs/dataset/country_chunks.yaml -o data/enc-country --encoded 1.0 [--shard 0/2]
root: ../../../shared/data/kitti_odometry/poses
defaults:
  sensor: hdl64e
  moving_objects: true
  split: train
chunks:
  - {prefix: k00, trajectory: 00.txt, chunk_scans: 40, every_scans: 150, seed: 100000, worlds: [country]}
  - {prefix: k01, trajectory: 01.txt, chunk_scans: 40, every_scans: 150, seed: 101000, worlds: [country], mount_tilt_deg: 4.0}
  - {prefix: k02, trajectory: 02.txt, chunk_scans: 40, every_scans: 150, seed: 102000, worlds: [country], mount_tilt_deg: 4.0}
  - {prefix: k03, trajectory: 03.txt, chunk_scans: 40, every_scans: 150, seed: 103000, worlds: [country]}
  - {prefix: k04, trajectory: 04.txt, chunk_scans: 40, every_scans: 150, seed: 104000, worlds: [country], mount_tilt_deg: 4.0}
  - {prefix: k05, trajectory: 05.txt, chunk_scans: 40, every_scans: 150, seed: 105000, worlds: [country]}
  - {prefix: k06, trajectory: 06.txt, chunk_scans: 40, every_scans: 150, seed: 106000, worlds: [country], mount_tilt_deg: 4.0}
  - {prefix: k07, trajectory: 07.txt, chunk_scans: 40, every_scans: 150, seed: 107000, worlds: [country]}
