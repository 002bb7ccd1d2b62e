# SPDX-License-Identifier: MIT
"""Readers and writers of logs, trajectories and maps."""
