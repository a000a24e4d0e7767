#!/usr/bin/env bash
# Builds the fuzz harnesses with clang's libFuzzer + ASan + UBSan and runs each for $1 seconds
# (default 30) from the seed corpus in tests/fuzz/corpus/. Prints execs and exits non-zero on a
# crash or a violated invariant.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
seconds=${1:-30}
out="$root/build/fuzz"
mkdir -p "$out"
CXX=${CXX_FUZZ:-clang++-14}
command -v "$CXX" >/dev/null || { echo "$CXX not found (apt-get install -y clang-14)"; exit 1; }
flags=(-O1 -g -std=c++17 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -ffp-contract=off
       -I "$root/cpp/include" -I /usr/include/eigen3)
src=("$root/cpp/src/p3p.cpp" "$root/cpp/src/quaternion.cpp" "$root/cpp/src/dataset.cpp" "$root/cpp/src/scoring.cpp"
     "$root/cpp/src/camera.cpp" "$root/cpp/src/pnp_problem.cpp" "$root/cpp/src/robust_lm.cpp" "$root/cpp/src/ransac.cpp"
     "$root/cpp/src/p4p.cpp")
for harness in p3p robust; do
  max_len=256  # a P3P input is 145 bytes; the robust harness reads up to 35 points
  [ "$harness" = robust ] && max_len=2048
  "$CXX" "${flags[@]}" "$here/fuzz_$harness.cpp" "${src[@]}" -o "$out/fuzz_$harness"
  work="$out/corpus_$harness"
  mkdir -p "$work"
  cp -n "$here/corpus/$harness/"* "$work/" 2>/dev/null || true
  "$out/fuzz_$harness" "$work" -seed=1 -max_total_time="$seconds" -print_final_stats=1 -max_len="$max_len" 2> "$out/$harness.log" || {
    tail -40 "$out/$harness.log"; exit 1; }
  grep -E "stat::number_of_executed_units|stat::average_exec_per_sec" "$out/$harness.log" | sed "s/^/$harness: /"
done
echo "fuzz: all harnesses passed"
