#!/usr/bin/env bash
# Checks that the core, the command and the SIMD kernels compile for a non-x86 CPU (aarch64, an
# ARM robot computer): every translation unit of the core library and the command, and every
# plugin or test source that reaches a SIMD kernel, goes through Debian's cross compiler with
# -fsyntax-only, with the flags the build gave it (build/compile_commands.json). An x86
# intrinsic, target attribute or __builtin_cpu_supports outside its architecture guard fails here.
#
# Nothing is linked (there are no aarch64 OpenCV libraries to link), so this checks the code, not
# the libraries. Headers: the cross compiler's own (libstdc++, glibc, the compiler's intrinsics:
# arm_neon.h, no immintrin.h) come first; the libraries' headers (Eigen, OpenCV, yaml-cpp, PCL,
# ...) are taken from /usr/include after them (-idirafter). Those are the same files on arm64
# (Multi-Arch: same or foreign packages); the arch-specific ones, under
# /usr/include/x86_64-linux-gnu (OpenCV's cvconfig.h, which its public headers include only when
# building OpenCV itself; Qt's), are dropped from the include path.
#
# Usage: bash .ci/cross-check.sh [BUILD_DIR]   (a configured build folder; default build)
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir="${1:-build}"
cxx="${CROSS_CXX:-aarch64-linux-gnu-g++}"
if ! command -v "$cxx" > /dev/null; then
  bash .ci/install-packages.sh cross-check g++-aarch64-linux-gnu
fi
db="$build_dir/compile_commands.json"
[ -f "$db" ] || { echo "cross-check: $db not found: configure $build_dir first" >&2; exit 2; }
start=$(date +%s)
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

# The translation units checked besides the core's and the command's: every source that uses x86
# intrinsics, CPU checks or target attributes, or includes (directly or through other headers of
# the project) a header that does; today the plugins and tests with SIMD kernels.
markers='immintrin\.h|x86intrin\.h|__builtin_cpu_supports|__attribute__\(\(target'
markers+='|STEREOBENCH_X86_SIMD'
grep -rlE "$markers" plugins datasets reports tests --include='*.h' --include='*.cc' \
  > "$work/simd.txt" || true
while :; do
  headers=$(grep '\.h$' "$work/simd.txt" | sed 's/[.]/[.]/g' | paste -sd '|' -)
  [ -n "$headers" ] || break
  sort -u "$work/simd.txt" <(grep -rlE "#include \"($headers)\"" plugins datasets reports tests \
    --include='*.h' --include='*.cc' || true) > "$work/next.txt"
  cmp -s "$work/next.txt" <(sort -u "$work/simd.txt") && break
  mv "$work/next.txt" "$work/simd.txt"
done
grep '\.cc$' "$work/simd.txt" | sed "s|^|$(pwd)/|" > "$work/extra.txt" || true

# One line per translation unit: its folder, then the cross compiler's command. CMake reads the
# JSON (no jq or python in CI).
cat > "$work/extract.cmake" <<'EOF'
cmake_minimum_required(VERSION 3.22)
file(READ "${DB}" json)
file(STRINGS "${UNITS}" tests)
string(JSON count LENGTH "${json}")
math(EXPR last "${count} - 1")
set(out "")
set(done "")
foreach(i RANGE ${last})
  string(JSON file GET "${json}" ${i} file)
  string(JSON dir GET "${json}" ${i} directory)
  string(JSON command GET "${json}" ${i} command)
  file(RELATIVE_PATH rel "${ROOT}" "${file}")
  if(NOT rel MATCHES "^(core|app)/" AND NOT file IN_LIST tests OR file IN_LIST done)
    continue()
  endif()
  list(APPEND done "${file}")
  # Drop the compiler, the output and -c; keep the defines, the include folders (less the
  # arch-specific ones) and the language flags.
  separate_arguments(args UNIX_COMMAND "${command}")
  list(POP_FRONT args)
  set(kept "")
  set(pending "")
  foreach(a IN LISTS args)
    if(pending STREQUAL "-o")
      set(pending "")
    elseif(NOT pending STREQUAL "")
      if(NOT a MATCHES "x86_64-linux-gnu")
        list(APPEND kept "${pending}" "${a}")
      endif()
      set(pending "")
    elseif(a STREQUAL "-o" OR a STREQUAL "-I" OR a STREQUAL "-isystem")
      set(pending "${a}")
    elseif(NOT (a MATCHES "^-I.*x86_64-linux-gnu" OR a STREQUAL "-c" OR a STREQUAL "${file}"))
      list(APPEND kept "${a}")
    endif()
  endforeach()
  set(line "")
  foreach(a IN LISTS kept)
    string(REPLACE "'" "'\\''" a "${a}")
    string(APPEND line " '${a}'")
  endforeach()
  string(APPEND out "${dir}\t${file}\t${line}\n")
endforeach()
file(WRITE "${OUT}" "${out}")
EOF
cmake -DDB="$db" -DUNITS="$work/extra.txt" -DROOT="$(pwd)" -DOUT="$work/units.txt" \
  -P "$work/extract.cmake"

# One compile: prints its errors under the file's name, leaves a mark when it fails.
cat > "$work/one.sh" <<'EOF'
IFS=$'\t' read -r dir file flags <<< "$1"
cd "$dir"
if ! log="$(eval "\"$CXX\" $flags -idirafter /usr/include -fsyntax-only \"$file\"" 2>&1)"; then
  printf 'cross-check: FAILED %s\n%s\n' "$file" "$log" >&2
  touch "$MARKS/$(basename "$file").failed"
fi
EOF
mkdir "$work/marks"
units=$(wc -l < "$work/units.txt")
tr '\n' '\0' < "$work/units.txt" |
  CXX="$cxx" MARKS="$work/marks" xargs -0 -n 1 -P "$(nproc 2>/dev/null || echo 2)" \
    bash "$work/one.sh"
failed=$(find "$work/marks" -name '*.failed' | wc -l)
echo "cross-check: $cxx -fsyntax-only: $((units - failed)) of $units translation units" \
  "compile for aarch64 ($(( $(date +%s) - start )) s)"
[ "$failed" -eq 0 ]
