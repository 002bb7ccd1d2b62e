# Short drives through worlds of their own, each set under its own drive prefix, for CNN-t:
#   turn  160 junction manoeuvres (drive_style turns: 1.5-6 m/s on 5-15 m radii, 6 s each)
#   r     pieces of 40 scans every 200 of the real KITTI 00-07 trajectories
#   s, e  pieces every 70 scans of 00-07, half of them with the sensor tilted by up to 4 deg
#   f     the same from scan 35 on (the pieces between those of s and e)
# 941 drives, 40,840 scans (11 GB encoded at 1 deg).
#   cnnslam dataset recipes/datasets/pieces_chunks.yaml -o data/enc-pieces --encoded 1.0 [--shard 0/2]
root: ../../../shared/data/kitti_odometry/poses   # trajectories are relative to this folder
defaults:
  sensor: hdl64e
  moving_objects: true
  split: train
chunks:
  - {prefix: turn, seconds: 6.0, count: 160, seed: 50000, drive_style: turns, worlds: [urban, country, highway, urban]}
  - {prefix: r00, trajectory: 00.txt, chunk_scans: 40, every_scans: 200, seed: 60000, worlds: [highway, country, urban]}
  - {prefix: r01, trajectory: 01.txt, chunk_scans: 40, every_scans: 200, seed: 61000, worlds: [urban, country]}
  - {prefix: r02, trajectory: 02.txt, chunk_scans: 40, every_scans: 200, seed: 62000, worlds: [urban, highway, country]}
  - {prefix: r03, trajectory: 03.txt, chunk_scans: 40, every_scans: 200, seed: 63000, worlds: [highway, urban]}
  - {prefix: r04, trajectory: 04.txt, chunk_scans: 40, every_scans: 200, seed: 64000, worlds: [urban, country]}
  - {prefix: r05, trajectory: 05.txt, chunk_scans: 40, every_scans: 200, seed: 65000, worlds: [highway, country]}
  - {prefix: r06, trajectory: 06.txt, chunk_scans: 40, every_scans: 200, seed: 66000, worlds: [country, highway]}
  - {prefix: r07, trajectory: 07.txt, chunk_scans: 40, every_scans: 200, seed: 67000, worlds: [highway, country]}
  - {prefix: s00, trajectory: 00.txt, chunk_scans: 40, every_scans: 70, seed: 80000, worlds: [urban, country, urban, highway]}
  - {prefix: s01, trajectory: 01.txt, chunk_scans: 40, every_scans: 70, seed: 81000, worlds: [highway, country], mount_tilt_deg: 4.0}
  - {prefix: s02, trajectory: 02.txt, chunk_scans: 40, every_scans: 70, seed: 82000, worlds: [country, urban, highway, urban], mount_tilt_deg: 4.0}
  - {prefix: s03, trajectory: 03.txt, chunk_scans: 40, every_scans: 70, seed: 83000, worlds: [urban, country]}
  - {prefix: s04, trajectory: 04.txt, chunk_scans: 40, every_scans: 70, seed: 84000, worlds: [country, highway], mount_tilt_deg: 4.0}
  - {prefix: s05, trajectory: 05.txt, chunk_scans: 40, every_scans: 70, seed: 85000, worlds: [urban, country, urban]}
  - {prefix: s06, trajectory: 06.txt, chunk_scans: 40, every_scans: 70, seed: 86000, worlds: [urban, highway], mount_tilt_deg: 4.0}
  - {prefix: s07, trajectory: 07.txt, chunk_scans: 40, every_scans: 70, seed: 87000, worlds: [country, urban]}
  - {prefix: e00, trajectory: 00.txt, chunk_scans: 40, every_scans: 70, seed: 140000, worlds: [country, urban, country, highway]}
  - {prefix: e01, trajectory: 01.txt, chunk_scans: 40, every_scans: 70, seed: 141000, worlds: [country, highway], mount_tilt_deg: 4.0}
  - {prefix: e02, trajectory: 02.txt, chunk_scans: 40, every_scans: 70, seed: 142000, worlds: [country, urban, country], mount_tilt_deg: 4.0}
  - {prefix: e03, trajectory: 03.txt, chunk_scans: 40, every_scans: 70, seed: 143000, worlds: [country, urban]}
  - {prefix: e04, trajectory: 04.txt, chunk_scans: 40, every_scans: 70, seed: 144000, worlds: [country, highway], mount_tilt_deg: 4.0}
  - {prefix: e05, trajectory: 05.txt, chunk_scans: 40, every_scans: 70, seed: 145000, worlds: [urban, country, country]}
  - {prefix: e06, trajectory: 06.txt, chunk_scans: 40, every_scans: 70, seed: 146000, worlds: [country, highway, urban], mount_tilt_deg: 4.0}
  - {prefix: e07, trajectory: 07.txt, chunk_scans: 40, every_scans: 70, seed: 147000, worlds: [country, urban]}
  - {prefix: f00, trajectory: 00.txt, chunk_scans: 40, every_scans: 70, first_scan: 35, seed: 150000, worlds: [urban, country, highway, country]}
  - {prefix: f01, trajectory: 01.txt, chunk_scans: 40, every_scans: 70, first_scan: 35, seed: 151000, worlds: [country, highway], mount_tilt_deg: 4.0}
  - {prefix: f02, trajectory: 02.txt, chunk_scans: 40, every_scans: 70, first_scan: 35, seed: 152000, worlds: [urban, country, urban]}
  - {prefix: f03, trajectory: 03.txt, chunk_scans: 40, every_scans: 70, first_scan: 35, seed: 153000, worlds: [country, urban], mount_tilt_deg: 4.0}
  - {prefix: f04, trajectory: 04.txt, chunk_scans: 40, every_scans: 70, first_scan: 35, seed: 154000, worlds: [highway, country]}
  - {prefix: f05, trajectory: 05.txt, chunk_scans: 40, every_scans: 70, first_scan: 35, seed: 155000, worlds: [country, urban, country], mount_tilt_deg: 4.0}
  - {prefix: f06, trajectory: 06.txt, chunk_scans: 40, every_scans: 70, first_scan: 35, seed: 156000, worlds: [urban, highway, country]}
  - {prefix: f07, trajectory: 07.txt, chunk_scans: 40, every_scans: 70, first_scan: 35, seed: 157000, worlds: [urban, country], mount_tilt_deg: 4.0}
