#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz (clang-14, ASan + UBSan) in their own build dir and
# runs each one for a bounded time on a copy of its seed corpus (CI never writes into the
# repository). Fails on any crash, leak, timeout, out-of-memory or sanitizer report, and prints
# the executions of every target.
# Usage: bash .ci/fuzz.sh [BUILD_DIR]                      (default build-fuzz)
# Environment: FUZZ_SECONDS  seconds per target (default 45)
#              FUZZ_JOBS     targets run at once (default: the number of cores)
#              FUZZ_TARGETS  space-separated subset (default: every tests/fuzz/corpus/<target>)
#              FUZZ_SEED     libFuzzer's -seed (default 1; 0 = a new random seed every run)
# A fixed seed makes the CI gate close to repeatable: with the same corpus, a run follows the
# mutations of an earlier run with that seed as far as its time allows (a finding reproduces, a
# green gate does not turn red by chance); longer campaigns with other seeds (FUZZ_SEED=0) are
# where new inputs are found, and each finding becomes a corpus file and a regression test.
set -euo pipefail
cd "$(dirname "$0")/.."
root="$(pwd)"
build_dir="${1:-build-fuzz}"
seconds="${FUZZ_SECONDS:-45}"
jobs="${FUZZ_JOBS:-$(nproc 2>/dev/null || echo 2)}"
seed="${FUZZ_SEED:-1}"

# The compiler and libFuzzer runtime (Debian 12: clang-14, libclang-rt-14-dev).
bash .ci/install-packages.sh fuzz clang-14 libclang-rt-14-dev

# The compiler is chosen when the build dir is first configured (changing it later would make
# CMake throw the cache away).
[ -f "$build_dir/CMakeCache.txt" ] || export CC=clang-14 CXX=clang++-14
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release \
  -DSTEREOBENCH_FUZZ=ON -DSTEREOBENCH_BUILD_TESTS=ON -DSTEREOBENCH_BUILD_VIEWER=OFF \
  -DSTEREOBENCH_BUILD_BENCHMARKS=OFF
# Only the fuzz targets and what they link (core, datasets): no test, plugin or app is built.
cmake --build "$build_dir" --target stereobench_fuzz -j "$jobs"

if [ -n "${FUZZ_TARGETS:-}" ]; then
  read -r -a targets <<< "$FUZZ_TARGETS"
else
  targets=()
  for d in tests/fuzz/corpus/*/; do targets+=("$(basename "$d")"); done
fi

# Corpus copies, logs, crash inputs and the targets' scratch files: in memory when /dev/shm is
# writable (the file-based targets write several files per input).
tmp_base="${TMPDIR:-/tmp}"
[ -w /dev/shm ] && tmp_base=/dev/shm
work="$(mktemp -d "$tmp_base/stereobench-fuzz.XXXXXX")"
trap 'rm -rf "$work"' EXIT
# A UBSan report is a failure, like an ASan one; leaks are checked at the end of every input.
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export ASAN_OPTIONS="detect_leaks=1"

# Seeds from the project's own files, added to the copied corpus at run time.
extra_seeds() {
  case "$1" in
    pipeline_fuzz) echo pipelines/*.yaml tests/core_config/fixtures/*.yaml tests/compare/fixtures/*.yaml ;;
    experiment_fuzz) echo pipelines/experiments/*.yaml ;;
  esac
}
dict_for() {
  case "$1" in
    pipeline_fuzz | experiment_fuzz | native_yaml_fuzz | native_reader_fuzz | euroc_source_fuzz)
      echo "-dict=$root/tests/fuzz/yaml.dict" ;;
  esac
}

run_one() {
  local t="$1" dir="$work/$1"
  mkdir -p "$dir/corpus" "$dir/artifacts"
  cp tests/fuzz/corpus/"$t"/* "$dir/corpus/"
  # shellcheck disable=SC2046
  for f in $(extra_seeds "$t"); do cp "$f" "$dir/corpus/seed-$(basename "$f")"; done
  local rc=0
  # shellcheck disable=SC2046
  (cd "$dir" && STEREOBENCH_FUZZ_SCRATCH="$dir" timeout -k 30 $((seconds + 120)) "$root/$build_dir/tests/fuzz/$t" corpus \
     -max_total_time="$seconds" -seed="$seed" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
     -artifact_prefix="$dir/artifacts/" $(dict_for "$t") > "$dir/log" 2>&1) || rc=$?
  if [ "$rc" -eq 0 ] && grep -q "runtime error:" "$dir/log"; then rc=99; fi
  echo "$rc" > "$dir/rc"
}

start=$(date +%s)
running=0
for t in "${targets[@]}"; do
  [ -x "$build_dir/tests/fuzz/$t" ] || { echo "fuzz: $build_dir/tests/fuzz/$t was not built"; exit 1; }
  run_one "$t" &
  running=$((running + 1))
  if [ "$running" -ge "$jobs" ]; then wait -n || true; running=$((running - 1)); fi
done
wait || true

failed=0
echo "fuzz: seed $seed"
printf '%-24s %12s %10s %8s %s\n' target executions exec/s corpus result
for t in "${targets[@]}"; do
  dir="$work/$t"
  rc="$(cat "$dir/rc" 2>/dev/null || echo missing)"
  execs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$dir/log" | tail -1)"
  rate="$(sed -n 's/^stat::average_exec_per_sec: *//p' "$dir/log" | tail -1)"
  units="$(ls "$dir/corpus" | wc -l)"
  if [ "$rc" = 0 ]; then result=ok; else result="FAILED (rc $rc)"; failed=1; fi
  printf '%-24s %12s %10s %8s %s\n' "$t" "${execs:-?}" "${rate:-?}" "$units" "$result"
done
# Failing inputs are kept beside the build (not in the sources) for reproduction:
#   BUILD_DIR/tests/fuzz/<target> BUILD_DIR/fuzz-artifacts/<target>/<file>
artifacts="$build_dir/fuzz-artifacts"
rm -rf "$artifacts"
for t in "${targets[@]}"; do
  dir="$work/$t"
  [ "$(cat "$dir/rc" 2>/dev/null)" = 0 ] && continue
  mkdir -p "$artifacts/$t"
  cp "$dir"/artifacts/* "$dir/log" "$artifacts/$t/" 2>/dev/null || true
  echo "==== $t: last lines of the log"
  tail -n 60 "$dir/log"
  for a in "$dir"/artifacts/*; do
    [ -e "$a" ] || continue
    echo "==== $t: $(basename "$a") ($(stat -c %s "$a") bytes), first 1 KiB:"
    head -c 1024 "$a" | od -A d -c | head -n 40
  done
done
echo "fuzz: ${#targets[@]} targets, ${seconds} s each, $jobs at once, $(( $(date +%s) - start )) s"
exit "$failed"
