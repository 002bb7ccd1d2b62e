# SPDX-License-Identifier: MIT
"""LiDAR sensor models: beam tables, ring recovery and range-image encoding."""
