# Pieces of 40 scans of the real KITTI 00-07 trajectories through new worlds, half of them
# with the sensor mounted tilted by up to 4 deg: nine sets of the same 8 blocks, each set with
# its own first scans and seeds (about 229 drives, 9,160 scans and 2.5 GB encoded at 1 deg a
# set). Sets g-q train CNN-t, x and y the refiner.
#   cnnslam dataset recipes/datasets/worlds_chunks.yaml -o data/enc-worlds --encoded 1.0 [--shard 0/2]
root: ../../../shared/data/kitti_odometry/poses   # trajectories are relative to this folder
defaults:
  sensor: hdl64e
  moving_objects: true
  split: train
sets:   # drive names PREFIX + block prefix; pieces every 70 scans from first_scan; seed + block seed
  - {prefix: g, first_scan: 52, seed: 160000}
  - {prefix: h, first_scan: 10, seed: 170000}
  - {prefix: j, first_scan: 60, seed: 180000}
  - {prefix: m, first_scan: 25, seed: 190000}
  - {prefix: n, first_scan: 45, seed: 200000}
  - {prefix: p, first_scan: 18, seed: 210000}
  - {prefix: q, first_scan: 30, seed: 220000}
  - {prefix: x, first_scan: 15, seed: 400000}
  - {prefix: y, first_scan: 55, seed: 410000}
chunks:
  - {prefix: "00", trajectory: 00.txt, chunk_scans: 40, every_scans: 70, seed: 0, worlds: [country, urban, country, urban], mount_tilt_deg: 4.0}
  - {prefix: "01", trajectory: 01.txt, chunk_scans: 40, every_scans: 70, seed: 1000, worlds: [highway, country]}
  - {prefix: "02", trajectory: 02.txt, chunk_scans: 40, every_scans: 70, seed: 2000, worlds: [country, urban, highway], mount_tilt_deg: 4.0}
  - {prefix: "03", trajectory: 03.txt, chunk_scans: 40, every_scans: 70, seed: 3000, worlds: [urban, country]}
  - {prefix: "04", trajectory: 04.txt, chunk_scans: 40, every_scans: 70, seed: 4000, worlds: [country, urban], mount_tilt_deg: 4.0}
  - {prefix: "05", trajectory: 05.txt, chunk_scans: 40, every_scans: 70, seed: 5000, worlds: [urban, country, highway]}
  - {prefix: "06", trajectory: 06.txt, chunk_scans: 40, every_scans: 70, seed: 6000, worlds: [country, urban, country], mount_tilt_deg: 4.0}
  - {prefix: "07", trajectory: 07.txt, chunk_scans: 40, every_scans: 70, seed: 7000, worlds: [country, highway]}
