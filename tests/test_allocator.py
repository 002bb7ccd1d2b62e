"""The allocator setting that keeps a CNN step's large blocks in the heap (cnnslam/runtime.py)."""

import platform
import subprocess
import sys

import pytest

CHURN = """
import resource, sys
import numpy as np
from cnnslam.runtime import reuse_large_blocks
if sys.argv[1] == "on":
    assert reuse_large_blocks() and reuse_large_blocks()  # once per process, then a no-op
a = np.ones(64 << 17); del a  # 64 MiB, as a training step's activations
f0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
for _ in range(4):
    a = np.ones(64 << 17); del a
print((resource.getrusage(resource.RUSAGE_SELF).ru_minflt - f0) / 4)
"""


@pytest.mark.skipif(
    platform.system() != "Linux" or platform.libc_ver()[0] != "glibc", reason="glibc only"
)
def test_large_blocks_are_reused_instead_of_faulted_in_again():
    def faults(mode: str) -> float:
        done = subprocess.run([sys.executable, "-c", CHURN, mode], capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
        return float(done.stdout)

    # A fresh 64 MiB mapping faults at least once per 2 MiB (huge) page when written.
    assert faults("off") >= 32
    assert faults("on") < 4
