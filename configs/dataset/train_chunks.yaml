# The training set of the shipped model: many short drives (490, 22800 scans, 6 GB of matrices),
# each through its own seeded world,
# so the network cannot learn places and their speeds (a few long drives let it). Pieces of the
# real KITTI 00-07 ground truth (their speed and turn profiles) plus random car drives (0-25 m/s,
# stops, turns, hills). Written straight as training matrices, without logs:
#   cnnslam dataset configs/dataset/train_chunks.yaml -o data/enc --encoded 1.0 [--shard 0/2]
# The test sequences stay the logs of default_model.yaml (08-10, data/sim).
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
