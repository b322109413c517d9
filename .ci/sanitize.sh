#!/usr/bin/env bash
# The test suite under AddressSanitizer + UndefinedBehaviorSanitizer (gcc), in its own build dir:
# every library, plugin (test plugins too), executable and test gets -fsanitize=address,undefined
# through stereobench_target_defaults (STEREOBENCH_SANITIZE=ON); plugins link libasan themselves,
# so -Wl,--no-undefined still holds.
# Usage: bash .ci/sanitize.sh [BUILD_DIR]            (default build-sanitize)
#
# To fit CI's budget: -O1 (assertions stay on: no NDEBUG), no benchmarks, a unity build (8 sources
# of a target compiled as one: 0.81 of the CPU time on the 32 targets measured, 0.43-0.51 for the
# reports and datasets libraries, no gain for single-file plugins) and UBSan without its alignment
# check (cmake/StereobenchHelpers.cmake says why). A "redefinition of ... {anonymous}::X" here and
# not in the normal build means two files of one target both define X in an unnamed namespace:
# share one copy (core/src/strings.h, tests/common/) or give each its own name.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir="${1:-build-sanitize}"
jobs="$(nproc 2>/dev/null || echo 2)"

bash .ci/setup.sh "$build_dir" -DSTEREOBENCH_SANITIZE=ON -DSTEREOBENCH_BUILD_BENCHMARKS=OFF \
  -DCMAKE_CXX_FLAGS_RELEASE="-O1 -g1" -DCMAKE_C_FLAGS_RELEASE="-O1 -g1" -DCMAKE_UNITY_BUILD=ON

# Leaks in third-party code we do not control (reported through the libraries' own frames).
cat > "$build_dir/lsan.supp" <<'SUPP'
# OpenCV's videoio probes USB cameras through libusb and libgphoto2 and keeps what they found.
leak:libusb_get_device_list
leak:libgphoto2
# cairo's text (the report's plots) goes through fontconfig, which keeps its pattern cache to the
# end (a 20-line cairo program that draws one string leaks 645 bytes in libfontconfig under LSan).
leak:libfontconfig
SUPP

# Leaks are errors; the first ASan or UBSan report aborts the test that caused it.
asan="detect_leaks=1:abort_on_error=1"
export ASAN_OPTIONS="$asan"
export LSAN_OPTIONS="suppressions=$(pwd)/$build_dir/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# Its own synthetic-sequence cache, so that the sanitized generator is exercised too.
export STEREOBENCH_CACHE_DIR="$(pwd)/$build_dir/cache"

# Some cases run in later passes, still under ASan + UBSan but with other options:
# - a compare run that the test crashes with SIGSEGV must be seen dying by SIGSEGV, which ASan's
#   own SEGV handler would turn into SIGABRT (handle_segv=0);
# - a capture that does not open makes OpenCV probe every backend, libgphoto2 among them, whose
#   leaks come from port modules it unloads again: only the slow unwinder reaches the frames the
#   suppression names (fast_unwind_on_malloc=0);
# - off-screen renders (VTK through Mesa's software GL under Xvfb) leak inside Mesa's driver,
#   which is unloaded before the report and cannot be named: leak checking off (detect_leaks=0),
#   memory errors and UB still checked. Their leaks are Mesa's, not ours. The interactive `view`
#   under Xvfb goes through the same driver; with leak checking on, LeakSanitizer's tracer crashed
#   at its exit once in four runs on a loaded machine ("Tracer caught signal 11", "LeakSanitizer
#   has encountered a fatal error": the sanitizer's own stop-the-world, not a report), so it runs
#   in that pass too;
other='^(compare_test\.CompareCommand\.CrashedAndHungRuns|live_io_test\.StereoCapture\.AStreamThatDoesNotOpen)'
render='^(viewer_test\.Render\.|viewer_test\.FramingRender\.|viewer_test\.Cli\.Render|viewer_test\.Cli\.ViewOpensAWindow|compare_test\.CompareCommand\.RepeatsGiveMeanAndStdAndRenders|compare_test\.ReportOutputs\.)'
# - the `stereobench live` runs: at the exit of the one that plays its camera to the end,
#   LeakSanitizer's tracer crashed (SIGSEGV) on a bogus dynamic-TLS range of the main thread
#   (LSAN_OPTIONS=verbosity=1:log_threads=1 shows "DTLS 29 at 0x2594-0x400003696": an entry of
#   libsanitizer's own __tls_get_addr bookkeeping; GCC 12's libsanitizer with glibc 2.36, not our
#   code). They run with use_tls=0: thread-local storage is not scanned for pointers, and what
#   third-party libraries keep only there (GDAL and GLib, which OpenCV's image codecs load, and
#   ld.so's DTV) is suppressed by name. Leaks of ours are still found (a leak planted in the live
#   source's Open() was reported).
live='^live_e2e_test\.'
# Not run here: accuracy figures over whole sequences, which the release stage (test.sh) checks.
# Sanitizers find memory errors and UB in code paths, not in figures, and these tests repeat
# paths that shorter tests run under ASan + UBSan in this stage: the kim-* pipelines
# (RightDetectionThreadChangesNoResult, both threading modes), KITTI through every pipeline
# (NoPipelineWritesGarbageWithoutEncoders, FirstSliceOnKitti06), stereo-vo and its fused variant
# (StereoVo.KittiVisionOnlyBeatsLibviso2AndFusionBeatsBoth), the road-bend generator
# (road_bend_test). In the release stage they take 240 s of the suite's 1430 s of test time.
# The rough-road runs (uneven ground at 1.2 m a frame, its low-contrast variant, road-bend at
# 12 m/s; about 90 s in the release stage) likewise: the generator's terrain, shake and contrast
# code runs here in the RoughRoad generator tests, lk_pyramid's retry in its unit test.
accuracy='^(e2e_test\.EndToEnd\.FeatureMapPaperRelationsOn(StraightRuns|Kitti06)|e2e_stereo_vo_test\.StereoVo\.(RoadBendAtRoadSpeed|RoughRoad(VisionOnlySixDof|FusionBeatsEncodersAndVision|LowContrastVisionOnly)|RoadBendAtTwelveMetresPerSecondVisionOnly))$'
cat "$build_dir/lsan.supp" - > "$build_dir/lsan-tls.supp" <<'SUPP'
leak:libgdal
leak:g_malloc0
leak:_dl_resize_dtv
leak:add_to_global_resize
SUPP
status=0
ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" -E "$other|$render|$live|$accuracy" || status=1
ASAN_OPTIONS="$asan:handle_segv=0:fast_unwind_on_malloc=0" \
  ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" -R "$other" || status=1
ASAN_OPTIONS="detect_leaks=0:abort_on_error=1" \
  ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" -R "$render" || status=1
LSAN_OPTIONS="suppressions=$(pwd)/$build_dir/lsan-tls.supp:print_suppressions=0:use_tls=0" \
  ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" -R "$live" || status=1
exit "$status"
