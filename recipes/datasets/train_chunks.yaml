# 490 short drives (22,800 scans, 6 GB encoded at 1 deg), each through its own seeded world, so
# that a network must read the motion from the frames and cannot learn places and their speeds:
# pieces of 40 scans of the real KITTI 00-07 ground truth and random car drives (0-25 m/s,
# stops, turns, hills), then the same again with the sensor tilted by up to 4 deg.
#   cnnslam dataset recipes/datasets/train_chunks.yaml -o data/enc --encoded 1.0 [--shard 0/2]
root: ../../../shared/data/kitti_odometry/poses
defaults:
  sensor: hdl64e
  moving_objects: true
  split: train
chunks:
  - {prefix: k00, trajectory: 00.txt, chunk_scans: 40, every_scans: 100, seed: 10000, worlds: [urban, country, urban, highway]}
  - {prefix: k01, trajectory: 01.txt, chunk_scans: 40, every_scans: 100, seed: 11000, worlds: [highway, country]}
  - {prefix: k02, trajectory: 02.txt, chunk_scans: 40, every_scans: 100, seed: 12000, worlds: [country, urban, country, highway]}
  - {prefix: k03, trajectory: 03.txt, chunk_scans: 40, every_scans: 100, seed: 13000, worlds: [country, urban]}
  - {prefix: k04, trajectory: 04.txt, chunk_scans: 40, every_scans: 100, seed: 14000, worlds: [highway, country]}
  - {prefix: k05, trajectory: 05.txt, chunk_scans: 40, every_scans: 100, seed: 15000, worlds: [urban, country]}
  - {prefix: k06, trajectory: 06.txt, chunk_scans: 40, every_scans: 100, seed: 16000, worlds: [urban, highway]}
  - {prefix: k07, trajectory: 07.txt, chunk_scans: 40, every_scans: 100, seed: 17000, worlds: [urban, country]}
  - {prefix: car, seconds: 6.0, count: 80, seed: 20000, worlds: [urban, country, highway]}
  # The same pieces again through new worlds, the sensor mounted with up to 4 deg of roll and
  # pitch: the motion in the sensor frame then has a vertical part (as KITTI 08's has).
  - {prefix: t00, trajectory: 00.txt, chunk_scans: 40, every_scans: 100, seed: 30000, worlds: [country, urban, highway, urban], mount_tilt_deg: 4.0}
  - {prefix: t01, trajectory: 01.txt, chunk_scans: 40, every_scans: 100, seed: 31000, worlds: [country, highway], mount_tilt_deg: 4.0}
  - {prefix: t02, trajectory: 02.txt, chunk_scans: 40, every_scans: 100, seed: 32000, worlds: [urban, country, highway, country], mount_tilt_deg: 4.0}
  - {prefix: t03, trajectory: 03.txt, chunk_scans: 40, every_scans: 100, seed: 33000, worlds: [urban, country], mount_tilt_deg: 4.0}
  - {prefix: t04, trajectory: 04.txt, chunk_scans: 40, every_scans: 100, seed: 34000, worlds: [country, highway], mount_tilt_deg: 4.0}
  - {prefix: t05, trajectory: 05.txt, chunk_scans: 40, every_scans: 100, seed: 35000, worlds: [country, urban], mount_tilt_deg: 4.0}
  - {prefix: t06, trajectory: 06.txt, chunk_scans: 40, every_scans: 100, seed: 36000, worlds: [highway, urban], mount_tilt_deg: 4.0}
  - {prefix: t07, trajectory: 07.txt, chunk_scans: 40, every_scans: 100, seed: 37000, worlds: [country, urban], mount_tilt_deg: 4.0}
  - {prefix: tcar, seconds: 6.0, count: 80, seed: 40000, worlds: [country, highway, urban], mount_tilt_deg: 4.0}
