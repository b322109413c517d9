#!/usr/bin/env bash
# The main job: set everything up, then run the feature-map paper's comparison (encoder-only vs
# feature matching vs the proposed block-matching recovery, five synthetic straight runs) and the
# first slice, and print where the report and renders are.
set -euo pipefail
cd "$(dirname "$0")/.."
bash .ci/setup.sh build
build/bin/stereobench run pipelines/first-slice.yaml \
  --dataset "synthetic:straight?seed=1" --out results/first-slice
build/bin/stereobench compare pipelines/experiments/kim-table1.yaml --out results/kim-table1
echo
echo "report:  $(pwd)/results/kim-table1/report.md (and report.html, tables.csv, tables.tex,"
echo "         results.csv, figures.tex, plots/; metrics.json in every run folder)"
echo "renders: $(pwd)/results/kim-table1/renders/"
