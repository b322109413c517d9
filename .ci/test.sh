#!/usr/bin/env bash
# Set everything up, build, and run the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash .ci/setup.sh build
# CI installs chromium (.ci/setup.sh): the report's browser test must run, not skip.
export STEREOBENCH_REQUIRE_BROWSER=1
# A one-node Slurm cluster on this machine for `compare --executor slurm`
# (tests/compare/slurm_executor_test.cc), stopped when the tests end. Those tests fail, rather
# than skip, when it cannot start; STEREOBENCH_REQUIRE_SLURM=0 lets them skip instead. slurmd
# must run as root to start jobs as their user: as another user they skip, saying so.
if [ "$(id -u)" -eq 0 ]; then
  export STEREOBENCH_REQUIRE_SLURM="${STEREOBENCH_REQUIRE_SLURM:-1}"
else
  echo "test.sh: not root: slurmd cannot start jobs, the Slurm tests will skip" >&2
  export STEREOBENCH_REQUIRE_SLURM="${STEREOBENCH_REQUIRE_SLURM:-0}"
fi
if slurm_env="$(bash .ci/slurm-cluster.sh start)"; then
  eval "$slurm_env"
  trap 'bash .ci/slurm-cluster.sh stop' EXIT
else
  echo "test.sh: the Slurm cluster did not start; the Slurm tests will say why" >&2
fi
ctest --test-dir build --output-on-failure -j "$(nproc 2>/dev/null || echo 2)"
# Out-of-tree plugins against the installed package; the core and SIMD kernels for aarch64.
bash .ci/install-check.sh build
bash .ci/cross-check.sh build
