"""cnnslam: CNN LiDAR odometry with IMU rotation in a GTSAM pose graph (Velas et al., 2018)."""

__version__ = "0.1.0"
