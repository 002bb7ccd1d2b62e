# A tiny simulated suite for CI: 3 sequences x 30 scans (3 s each), VLP-16 to stay small.
defaults:
  sensor: vlp16          # hdl64e | vlp16 | vlp32c | os1-64 | os1-128
  imu_grade: oxts-rt3003 # oxts-rt3003 | mems | perfect
  moving_objects: true
sequences:
  - {name: "00", split: train, world: urban, seconds: 3.0, seed: 0}
  - {name: "01", split: val, world: country, seconds: 3.0, seed: 1}
  - {name: "02", split: test, world: highway, seconds: 3.0, seed: 2}
