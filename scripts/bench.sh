#!/usr/bin/env bash
# Installs rangefuse and runs every benchmark; each prints its numpy baseline and the ratio.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/python.sh
bash scripts/bootstrap.sh plot
for bench in benchmarks/bench_*.py; do
  "$PYTHON" "$bench"
done
