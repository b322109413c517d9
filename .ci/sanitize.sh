#!/usr/bin/env bash
# The test suite under AddressSanitizer + UndefinedBehaviorSanitizer (gcc), in its own build dir:
# every library, plugin (test plugins too), executable and test gets -fsanitize=address,undefined
# through stereobench_target_defaults (STEREOBENCH_SANITIZE=ON); plugins link libasan themselves,
# so -Wl,--no-undefined still holds.
# Usage: bash .ci/sanitize.sh [BUILD_DIR]            (default build-sanitize)
#
# To fit CI's budget: -O1 (assertions stay on: no NDEBUG), no benchmarks, and no viewer: the
# viewer's tests spend their time in uninstrumented VTK/Mesa rendering under Xvfb, and run in the
# normal build (.ci/test.sh). Everything else runs, end-to-end tests included.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir="${1:-build-sanitize}"
jobs="$(nproc 2>/dev/null || echo 2)"

bash .ci/setup.sh "$build_dir" -DSTEREOBENCH_SANITIZE=ON -DSTEREOBENCH_BUILD_BENCHMARKS=OFF \
  -DSTEREOBENCH_BUILD_VIEWER=OFF -DCMAKE_CXX_FLAGS_RELEASE="-O1 -g1" -DCMAKE_C_FLAGS_RELEASE="-O1 -g1"

# Leaks in third-party code we do not control (reported through the libraries' own frames).
cat > "$build_dir/lsan.supp" <<'SUPP'
# OpenCV's videoio probes USB cameras through libusb and keeps the device list.
leak:libusb_get_device_list
SUPP

# Leaks are errors; the first ASan or UBSan report aborts the test that caused it.
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1"
export LSAN_OPTIONS="suppressions=$(pwd)/$build_dir/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# Its own synthetic-sequence cache, so that the sanitized generator is exercised too.
export STEREOBENCH_CACHE_DIR="$(pwd)/$build_dir/cache"
ctest --test-dir "$build_dir" --output-on-failure -j "$jobs"
