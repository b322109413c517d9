#!/usr/bin/env bash
# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer (gcc), in its own
# build dir: every library, plugin (test plugins too), executable and test gets
# -fsanitize=address,undefined through stereobench_target_defaults (STEREOBENCH_SANITIZE=ON).
# Usage: bash .ci/sanitize.sh [BUILD_DIR]            (default build-sanitize)
# -O1 keeps the run inside CI's budget; assertions stay on (no NDEBUG). Benchmarks are not built.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir="${1:-build-sanitize}"
jobs="$(nproc 2>/dev/null || echo 2)"

bash .ci/setup.sh "$build_dir" -DSTEREOBENCH_SANITIZE=ON -DSTEREOBENCH_BUILD_BENCHMARKS=OFF \
  -DCMAKE_CXX_FLAGS_RELEASE="-O1 -g1" -DCMAKE_C_FLAGS_RELEASE="-O1 -g1"

# Leaks are errors; the first ASan or UBSan report aborts the test that caused it.
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# Its own synthetic-sequence cache, so that the sanitized generator is exercised too.
export STEREOBENCH_CACHE_DIR="$(pwd)/$build_dir/cache"
ctest --test-dir "$build_dir" --output-on-failure -j "$jobs"
