# Cars that keep pace with the LiDAR (world.Traffic convoy: ahead or behind in its lane, or
# beside it in the next one, at most 3 m/s faster or slower). Test log 08 has a car that drives
# 2.6 m/s slower 3 m beside the sensor for 30 scans, and there the shipped CNN-t read the motion
# 0.12 m a scan short (with the traffic taken out: 0.01 m; 08's t_err 2.77 % -> 1.61 %). The
# other sets' traffic mostly passes by. Pieces of the real KITTI 00-07 speed and turn profiles
# and random drives through new worlds (urban and highway: the ones with a lane beside), a
# third with a tilted mount. 123 drives, 4,920 scans:
#   cnnslam dataset configs/dataset/convoy_chunks.yaml -o data/enc-convoy --encoded 1.0 [--shard 0/2]
root: ../../../shared/data/kitti_odometry/poses
defaults:
  sensor: hdl64e
  moving_objects: true
  split: train
  convoy: 2
chunks:
  - {prefix: k00, trajectory: 00.txt, chunk_scans: 40, every_scans: 220, seed: 120000, worlds: [urban, highway, urban]}
  - {prefix: k01, trajectory: 01.txt, chunk_scans: 40, every_scans: 110, seed: 121000, worlds: [highway], mount_tilt_deg: 4.0}
  - {prefix: k02, trajectory: 02.txt, chunk_scans: 40, every_scans: 220, seed: 122000, worlds: [urban, highway], convoy: 3}
  - {prefix: k03, trajectory: 03.txt, chunk_scans: 40, every_scans: 100, seed: 123000, worlds: [urban, country], mount_tilt_deg: 4.0}
  - {prefix: k04, trajectory: 04.txt, chunk_scans: 40, every_scans: 60, seed: 124000, worlds: [highway, urban]}
  - {prefix: k05, trajectory: 05.txt, chunk_scans: 40, every_scans: 160, seed: 125000, worlds: [urban, highway], convoy: 3}
  - {prefix: k06, trajectory: 06.txt, chunk_scans: 40, every_scans: 110, seed: 126000, worlds: [urban, highway], mount_tilt_deg: 4.0}
  - {prefix: k07, trajectory: 07.txt, chunk_scans: 40, every_scans: 110, seed: 127000, worlds: [urban, country, highway]}
  - {prefix: kcar, seconds: 4.0, count: 20, seed: 128000, worlds: [urban, highway], convoy: 3}
