# `cnnslam map --config configs/map_classifier_rotation.yaml LOG -o OUT` for logs without IMU: the
# rotation of every step from the roll, pitch and yaw classifiers of the paper's Sec. III-C
# (benchmarks/models/README.md) instead of CNN-R. Slow: ~0.6 s a scan on 2 CPU cores. Paths are
# relative to the folder cnnslam runs in (here: the repository root).
model:
  rotation_classifiers:
    - benchmarks/models/roll_classifier.pt
    - benchmarks/models/pitch_classifier.pt
    - benchmarks/models/yaw_classifier.pt
