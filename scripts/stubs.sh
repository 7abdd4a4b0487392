#!/usr/bin/env bash
# make stubs: build and install the module as the tests do, then regenerate
# python/rangefuse/_core/*.pyi from its signatures (scripts/make_stubs.py).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/python.sh
bash scripts/bootstrap.sh dev
"$PYTHON" scripts/make_stubs.py "$@"
