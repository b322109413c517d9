#!/usr/bin/env bash
# Checks the installed stereobench as a user outside the tree meets it: installs the build into a
# temporary prefix, builds the example plugin (tests/install/example_plugin) against it with
# find_package(stereobench) and stereobench_add_plugin(), then checks that PREFIX/bin/stereobench
# loads its own installed plugins (from the prefix, not the build tree) and the example with
# --plugin-path, and runs a pipeline that uses the example.
#
# Usage: bash .ci/install-check.sh [BUILD_DIR]   (a built build folder; default build)
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir="$(cd "${1:-build}" && pwd)"
start=$(date +%s)
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
prefix="$tmp/prefix"
fail() {
  echo "install-check: FAILED: $*" >&2
  exit 1
}
# The installed program must find everything by itself.
unset STEREOBENCH_PLUGIN_PATH

cmake --install "$build_dir" --prefix "$prefix" > "$tmp/install.log" ||
  { cat "$tmp/install.log" >&2; fail "cmake --install"; }
config="$(find "$prefix" -path '*/cmake/stereobench/stereobench-config.cmake' | head -n 1)"
[ -n "$config" ] || fail "no stereobench-config.cmake under $prefix"
for f in stereobench-config-version.cmake stereobench-targets.cmake StereobenchPlugin.cmake; do
  [ -f "$(dirname "$config")/$f" ] || fail "$f not installed beside $config"
done
sb="$prefix/bin/stereobench"
[ -x "$sb" ] || fail "$sb not installed"

# The example, configured against the prefix only (no package registry, no build tree).
example="$tmp/example"
cmake -S tests/install/example_plugin -B "$example" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF > "$tmp/configure.log" 2>&1 ||
  { cat "$tmp/configure.log" >&2; fail "configuring the example plugin"; }
found_dir="$(sed -n 's/^stereobench_DIR:PATH=//p' "$example/CMakeCache.txt")"
[ "$found_dir" = "$(dirname "$config")" ] ||
  fail "the example found stereobench in '$found_dir', not in the prefix ($(dirname "$config"))"
cmake --build "$example" > "$tmp/build.log" 2>&1 ||
  { cat "$tmp/build.log" >&2; fail "building the example plugin"; }
plugin="$(find "$example" -name 'libsb_detector_example_harris.so' | head -n 1)"
[ -n "$plugin" ] || fail "the example built no libsb_detector_example_harris.so"
# Its headers came from the prefix: no path of the source tree in its dependency file.
if grep -rqs "$(pwd)/core/include" "$example/CMakeFiles"; then
  fail "the example was compiled against the source tree's headers, not the installed ones"
fi

# The installed program: its libraries and plugins from the prefix, the example from
# --plugin-path.
if ldd "$sb" | grep -q "$build_dir"; then
  ldd "$sb" >&2
  fail "$sb loads libraries from the build tree"
fi
"$sb" plugins --json --plugin-path "$(dirname "$plugin")" > "$tmp/plugins.json" ||
  fail "$sb plugins --plugin-path $(dirname "$plugin")"
# name<TAB>path of every plugin `plugins --json` lists (the JSON read as JSON, not by line).
python3 -c 'import json, sys
for p in json.load(open(sys.argv[1]))["plugins"]: print(p["name"] + "\t" + p["path"])' \
  "$tmp/plugins.json" > "$tmp/plugins.tsv" || fail "$sb plugins --json is not valid JSON"
grep -qxF "example_harris	$plugin" "$tmp/plugins.tsv" ||
  fail "$sb plugins does not list example_harris from $plugin"
for name in shi_tomasi block_matching lk_pyramid rigid_3d3d dead_reckoning synthetic; do
  grep -q "^$name	$prefix/[^	]*/stereobench/plugins/" "$tmp/plugins.tsv" ||
    fail "$sb does not load its installed plugin $name from $prefix"
done
if grep -q "	$build_dir" "$tmp/plugins.tsv"; then
  fail "$sb loads plugins from the build tree $build_dir"
fi

# A pipeline with the example as its detector, on a short synthetic sequence.
cat > "$tmp/example-harris.yaml" <<'EOF'
name: example-harris
description: example_harris (built outside the tree) + block_matching + lk_pyramid + rigid_3d3d
detector:
  plugin: example_harris
  max_features: 300
stereo:
  - plugin: block_matching
    max_disparity_px: 128
tracker:
  plugin: lk_pyramid
estimator:
  plugin: rigid_3d3d
fusion:
  plugin: dead_reckoning
  source: auto
EOF
frames=20
STEREOBENCH_CACHE_DIR="$tmp/cache" "$sb" run "$tmp/example-harris.yaml" \
  --dataset "synthetic:straight?seed=1&frames=$frames" --out "$tmp/run" \
  --plugin-path "$(dirname "$plugin")" > "$tmp/run.log" 2>&1 ||
  { cat "$tmp/run.log" >&2; fail "$sb run with the example plugin"; }
poses=$(grep -vc '^#' "$tmp/run/trajectory.tum" || true)
[ "$poses" -eq "$frames" ] || fail "the run wrote $poses poses, expected $frames"
grep -q "example_harris" "$tmp/run/manifest.yaml" ||
  fail "the run's manifest does not name example_harris"
# The example detected features: frames.csv's detected counts are not all zero.
awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) if ($i == "detected") c = i; next }
         c && $c > 0 { found = 1 } END { exit !(c && found) }' "$tmp/run/frames.csv" ||
  fail "frames.csv shows no features detected by example_harris"
echo "install-check: installed into a temporary prefix; example_harris built against it, listed" \
  "and run by $prefix/bin/stereobench ($poses poses) ($(( $(date +%s) - start )) s)"
