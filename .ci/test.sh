#!/usr/bin/env bash
# Set everything up, build, and run the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash .ci/setup.sh build
# CI installs chromium (.ci/setup.sh): the report's browser test must run, not skip.
export STEREOBENCH_REQUIRE_BROWSER=1
ctest --test-dir build --output-on-failure -j "$(nproc 2>/dev/null || echo 2)"
