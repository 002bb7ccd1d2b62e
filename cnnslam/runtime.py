# SPDX-License-Identifier: MIT
"""Process-wide settings, made once by the entry points (the CLI, the trainer under torchrun).

The allocator: large freed blocks stay in the process heap (glibc) instead of going back to the
system.

A CNN step on the CPU allocates and frees activations of tens of MB. glibc serves blocks above
its mmap threshold (at most 32 MB when it adapts it) with fresh mmaps, so every step faults in and
zeroes those pages again: on 2 cores, half the CPU time of a training step went to the kernel.
With the threshold and the trim limit at 1 GiB the blocks are reused: a CNN-t N = 2 training
step (batch 32, 64 x 360) took 0.48 s instead of 0.95 s.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import functools
import logging

log = logging.getLogger(__name__)

_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3  # malloc.h
LIMIT = 1 << 30


@functools.cache  # once per process
def reuse_large_blocks() -> bool:
    """Raise glibc's mmap and trim thresholds to LIMIT. False where the C library is not glibc
    (macOS, musl): the setting is a speed-up, never required."""
    try:
        mallopt = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6").mallopt
    except (OSError, AttributeError):
        return False
    mallopt.argtypes, mallopt.restype = [ctypes.c_int, ctypes.c_int], ctypes.c_int
    done = bool(mallopt(_M_MMAP_THRESHOLD, LIMIT)) and bool(mallopt(_M_TRIM_THRESHOLD, LIMIT))
    if not done:
        log.debug("mallopt refused the thresholds; large blocks come from mmap")
    return done
