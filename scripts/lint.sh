#!/usr/bin/env bash
# clang-format and ruff, with the versions pinned in the 'dev' extra.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/python.sh
mapfile -t cxx < <(git ls-files '*.cpp' '*.hpp')
if [[ ${1:-} == --fix ]]; then
  clang-format -i "${cxx[@]}"
  "$PYTHON" -m ruff check --fix python tests benchmarks examples scripts
  "$PYTHON" -m ruff format python tests benchmarks examples scripts
  exit 0
fi
clang-format --dry-run -Werror "${cxx[@]}"
"$PYTHON" -m ruff check python tests benchmarks examples scripts
"$PYTHON" -m ruff format --check python tests benchmarks examples scripts
echo "lint.sh: clang-format and ruff clean"
