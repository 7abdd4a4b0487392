#!/usr/bin/env bash
# The whole test suite: C++ (Catch2, header checks, Cortex-M4 cross-compile,
# find_package consumer, examples) under ASan/UBSan, then pytest, then lint.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/python.sh
start=$SECONDS

bash scripts/bootstrap.sh dev

build=build/cpp-tests
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Debug -DRANGEFUSE_REQUIRE_ALL_TESTS=ON -DRANGEFUSE_SANITIZE=ON
cmake --build "$build" --parallel 2
ctest --test-dir "$build" --output-on-failure --parallel 2

# pytest exits 5 when it collects nothing: that is a failure here, not a pass.
# bootstrap.sh dev installed every optional dependency, so a test that would
# skip for lack of one fails instead (tests/python/conftest.py).
set +e
RANGEFUSE_REQUIRE_ALL_TESTS=1 "$PYTHON" -m pytest tests/python -q
status=$?
set -e
if ((status == 5)); then
  echo "test.sh: pytest collected no tests" >&2
  exit 1
fi
((status == 0)) || exit "$status"

bash scripts/lint.sh
echo "test.sh: all tests and lint passed in $((SECONDS - start)) s"
