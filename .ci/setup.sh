#!/usr/bin/env bash
# Installs the Debian 12 packages stereobench needs (when missing), configures and builds it.
# Usage: bash .ci/setup.sh [BUILD_DIR] [extra cmake arguments...]
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir="${1:-build}"
shift || true

bash .ci/install-packages.sh setup cmake g++ make pkg-config \
  libopencv-dev libeigen3-dev libceres-dev libpcl-dev libvtk9-dev libopenmpi-dev \
  libyaml-cpp-dev libgtest-dev libbenchmark-dev xvfb xauth \
  nlohmann-json3-dev libcli11-dev libcairo2-dev chromium slurm-wlm munge \
  libsqlite3-dev libbz2-dev liblz4-dev \
  python3-rosbag python3-sensor-msgs python3-geometry-msgs python3-nav-msgs python3-tf2-msgs \
  python3-std-msgs python3-yaml python3-pil

jobs="$(nproc 2>/dev/null || echo 2)"
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release "$@"
cmake --build "$build_dir" -j "$jobs"
