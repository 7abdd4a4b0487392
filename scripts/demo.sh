#!/usr/bin/env bash
# Installs rangefuse with matplotlib and runs the built-in demo into ./demo-out.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/python.sh
bash scripts/bootstrap.sh plot
"$PYTHON" -m rangefuse demo --out demo-out
