#!/usr/bin/env bash
# The main job: set everything up, then run the first slice on the built-in synthetic data and
# print where the results are.
set -euo pipefail
cd "$(dirname "$0")/.."
bash .ci/setup.sh build
out="results/first-slice"
build/bin/stereobench run pipelines/first-slice.yaml \
  --dataset "synthetic:straight?seed=1" --out "$out"
echo "results are in $(pwd)/$out"
