#!/usr/bin/env bash
# Creates .venv with cnnslam and its dependencies. Used by `make setup` (and so by `make demo`, `make test`).
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON=${PYTHON:-python3}
EXTRAS=${EXTRAS:-dev}

# Open3D needs libusb-1.0 at import time; a bare Debian/Ubuntu machine lacks it. The cache is
# read into a variable first and searched without a pipe: `ldconfig -p | grep -q` under pipefail
# fails whenever grep exits at the first match and ldconfig dies of SIGPIPE. /sbin/ldconfig for
# users whose PATH lacks /sbin.
ld_cache=$(ldconfig -p 2>/dev/null || /sbin/ldconfig -p 2>/dev/null || true)
if [[ "$ld_cache" != *libusb-1.0.so.0* ]]; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    echo "setup: installing libusb-1.0-0 (needed by open3d)"
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libusb-1.0-0 >/dev/null
  else
    echo "setup: open3d needs libusb-1.0 — install it first, e.g. 'sudo apt-get install libusb-1.0-0'" >&2
    exit 1
  fi
fi

[ -x .venv/bin/python ] || "$PYTHON" -m venv .venv
.venv/bin/python -m pip install -q --upgrade pip >/dev/null 2>&1 || true
# The CPU build of torch first: a plain `torch` requirement would pull a multi-GB CUDA build.
.venv/bin/python -m pip install -q "torch==2.13.0" 2>&1 | grep -v '^WARNING: Location' || true
.venv/bin/python -m pip install -q -e ".[${EXTRAS}]" 2>&1 | grep -v '^WARNING: Location' || true
.venv/bin/python -c "import cnnslam, torch, gtsam, open3d, mcap, small_gicp, map_closures" || { echo "setup: import check failed" >&2; exit 1; }
touch .venv/.setup-done
echo "setup: .venv ready (torch $(.venv/bin/python -c 'import torch; print(torch.__version__)'))"
