# SPDX-License-Identifier: MIT
"""Typed errors that say what was expected and what was found; the CLI prints them on one line."""


class CnnSlamError(Exception):
    """Base of every error the user can cause with bad input or configuration."""


class InputError(CnnSlamError):
    """A file or argument given by the user is unusable."""


class McapError(InputError):
    """An MCAP log or rosbag2 folder cannot be read as expected."""


class PointCloudError(InputError):
    """A sensor_msgs/PointCloud2 message cannot be decoded."""


class KittiError(InputError):
    """A KITTI odometry or raw folder is malformed."""


class TrajectoryError(InputError):
    """A KITTI or TUM trajectory file is malformed, or two trajectories do not match."""


class ConfigError(InputError):
    """A configuration file or option has an invalid value."""


class CheckpointError(InputError):
    """A model checkpoint is missing, corrupted or of another architecture."""


class SimulationError(InputError):
    """A simulator option (world, sensor, IMU grade, trajectory) is invalid."""


class DisplayError(CnnSlamError):
    """No display to open a viewer window on."""
