#!/usr/bin/env bash
# The whole test suite: C++ (Catch2, header checks, Cortex-M4 cross-compile,
# find_package consumer, examples) under ASan/UBSan, Catch2 again at -O2, then
# pytest, then lint.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/python.sh
start=$SECONDS

bash scripts/bootstrap.sh dev

build=build/cpp-tests
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Debug -DRANGEFUSE_REQUIRE_ALL_TESTS=ON -DRANGEFUSE_SANITIZE=ON
cmake --build "$build" --parallel 2
ctest --test-dir "$build" --output-on-failure --parallel 2

# The Catch2 suite again as a Release build compiles it (-O2, no sanitizers):
# what the optimiser changes, the sanitized Debug build cannot show.
optimised=build/cpp-tests-o2
cmake -S . -B "$optimised" -G Ninja -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_FLAGS_RELEASE=-O2 -DNDEBUG" \
  -DRANGEFUSE_BUILD_PYTHON=OFF -DRANGEFUSE_REQUIRE_ALL_TESTS=ON
cmake --build "$optimised" --parallel 2 --target rangefuse_tests
"$optimised/tests/rangefuse_tests"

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
