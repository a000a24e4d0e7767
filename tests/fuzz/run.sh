#!/usr/bin/env bash
# Builds the libFuzzer harnesses (clang++-14, libFuzzer + ASan + UBSan) and runs each for $1
# seconds (default 60, fixed seed) from its seed corpus in tests/fuzz/corpus/<harness>/.
# Usage: run.sh [SECONDS] [HARNESS...]   (harnesses: p3p batch dataset robust; default all)
# FUZZ_OUT (default build/fuzz) holds the binaries, the growing corpora, the logs and any crash
# input. Prints each harness's execs and exits non-zero on a crash or a violated invariant.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
seconds=${1:-60}
shift || true
harnesses=("$@")
[ ${#harnesses[@]} -gt 0 ] || harnesses=(p3p batch dataset robust)
out=${FUZZ_OUT:-$root/build/fuzz}
mkdir -p "$out"
CXX=${CXX_FUZZ:-clang++-14}
command -v "$CXX" >/dev/null || { echo "$CXX not found (apt-get install -y clang-14)"; exit 1; }
flags=(-O1 -g -std=c++17 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -ffp-contract=off
       -I "$root/cpp/include" -I /usr/include/eigen3)
# Every core source, so that what the core adds (e.g. a SIMD batch path behind lt_p3p_batch)
# is in each harness without editing this list.
core=("$root"/cpp/src/*.cpp)
for harness in "${harnesses[@]}"; do
  src=("${core[@]}")
  case $harness in
    p3p) max_len=256 ;;
    batch) max_len=4096; src+=("$root/wasm/lambdatwist_wasm.cpp") ;;
    dataset) max_len=4800 ;;
    robust) max_len=1024 ;;
    *) echo "unknown harness $harness"; exit 1 ;;
  esac
  "$CXX" "${flags[@]}" "$here/fuzz_$harness.cpp" "${src[@]}" -o "$out/fuzz_$harness"
  work="$out/corpus_$harness"
  mkdir -p "$work"
  cp -n "$here/corpus/$harness/"* "$work/" 2>/dev/null || true
  "$out/fuzz_$harness" "$work" -seed=1 -max_total_time="$seconds" -print_final_stats=1 -max_len="$max_len" \
    -artifact_prefix="$out/$harness-" 2> "$out/$harness.log" || {
    tail -40 "$out/$harness.log"; exit 1; }
  grep -E "stat::number_of_executed_units|stat::average_exec_per_sec" "$out/$harness.log" | sed "s/^/$harness: /"
done
echo "fuzz: all harnesses passed"
