# SPDX-License-Identifier: MIT
"""Training of the paper's networks on encoded, cached sequences (also under torchrun)."""

from cnnslam.training.trainer import TrainConfig, load_train_config, train

__all__ = ["TrainConfig", "load_train_config", "train"]
