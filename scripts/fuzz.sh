#!/usr/bin/env bash
# A long libFuzzer campaign under ASan and UBSan, outside CI (which runs each
# harness for 30 s in ctest): box_depth (single boxes and the batch split),
# distortion, tracker, assignment, fusion and frame (the rangers, rows and world frame).
#   scripts/fuzz.sh [SECONDS] [TARGET ...]   default 3600 s shared by every target;
#   corpora are kept in build/fuzz-corpus/TARGET
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-3600}
shift || true
targets=("$@")
((${#targets[@]})) || targets=(box_depth distortion tracker assignment fusion frame)
clangxx=$(command -v clang++ || command -v clang++-19 || command -v clang++-16 || command -v clang++-14 || true)
if [[ -z $clangxx ]]; then
  echo "fuzz.sh: clang++ not found; apt-get install clang libclang-rt-dev" >&2
  exit 2
fi
each=$((seconds / ${#targets[@]}))
for target in "${targets[@]}"; do
  mkdir -p "build/fuzz-corpus/$target"
  "$clangxx" -std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -Iinclude \
    "tests/fuzz/fuzz_$target.cpp" -o "build/fuzz_$target"
  echo "fuzz.sh: $target for $each s"
  "build/fuzz_$target" -max_total_time="$each" -max_len=4096 -timeout=20 -print_final_stats=1 \
    "build/fuzz-corpus/$target"
done
