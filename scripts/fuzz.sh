#!/usr/bin/env bash
# A long libFuzzer campaign of box_depth (single boxes and the batch split)
# under ASan and UBSan, outside CI (which runs it for 30 s in ctest).
#   scripts/fuzz.sh [SECONDS]    default 3600; the corpus is kept in build/fuzz-corpus
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-3600}
clangxx=$(command -v clang++ || command -v clang++-19 || command -v clang++-16 || command -v clang++-14 || true)
if [[ -z $clangxx ]]; then
  echo "fuzz.sh: clang++ not found; apt-get install clang libclang-rt-dev" >&2
  exit 2
fi
mkdir -p build/fuzz-corpus
"$clangxx" -std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -Iinclude \
  tests/fuzz/fuzz_box_depth.cpp -o build/fuzz_box_depth
exec build/fuzz_box_depth -max_total_time="$seconds" -max_len=4096 -print_final_stats=1 build/fuzz-corpus
