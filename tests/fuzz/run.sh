#!/usr/bin/env bash
# Builds the libFuzzer harnesses (clang++-14, libFuzzer + ASan + UBSan) and runs each for $1 seconds,
# two at a time (default 60, fixed seed), from its seed corpus in tests/fuzz/corpus/<harness>/.
# Usage: run.sh [SECONDS] [HARNESS...]   (harnesses: p3p batch dataset robust; default all)
#        run.sh --list                   (prints the harnesses: long.sh's default)
# FUZZ_OUT (default build/fuzz) holds the binaries, each run's corpus (a fresh copy of the
# committed one plus what the run found; FUZZ_KEEP_CORPUS=1 keeps growing it across runs), the
# logs and any crash input. Prints each harness's execs and "fuzz PASS|FAIL <harness>"; exits non-zero if any failed.
set -euo pipefail
all=(p3p batch dataset robust)
if [ "${1:-}" = --list ]; then echo "${all[@]}"; exit 0; fi
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
seconds=${1:-60}
shift || true
harnesses=("$@")
[ ${#harnesses[@]} -gt 0 ] || harnesses=("${all[@]}")
out=${FUZZ_OUT:-$root/build/fuzz}
mkdir -p "$out"
CXX=${CXX_FUZZ:-clang++-14}
command -v "$CXX" >/dev/null || { echo "$CXX not found (apt-get install -y clang-14)"; exit 1; }
# The library's floating-point flags (cpp/CMakeLists.txt), so that bit-identity checks hold as in the real build.
flags=(-O1 -g -std=c++17 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
       -ffp-contract=off -fno-math-errno -fno-trapping-math -DEIGEN_DONT_VECTORIZE -Wno-psabi
       -I "$root/cpp/include" -I "$root/cpp/src" -I /usr/include/eigen3)
# Every core source, so that what the core adds (e.g. a SIMD batch path behind lt_p3p_batch)
# is in each harness without editing this list.
# Compiled once into objects (two at a time, the harnesses' own sources with them), then linked
# into each harness.
mkdir -p "$out/obj"
sources=("$root"/cpp/src/*/*.cpp "$root/wasm/lambdatwist_wasm.cpp")
for harness in "${harnesses[@]}"; do
  [ -f "$here/fuzz_$harness.cpp" ] || { echo "unknown harness $harness"; exit 1; }
  sources+=("$here/fuzz_$harness.cpp")
done
printf '%s\n' "${sources[@]}" |
  xargs -P 2 -I{} sh -c 'cxx=$0 obj=$1; shift; exec "$cxx" "$@" -c "{}" -o "$obj/$(basename "{}" .cpp).o"' "$CXX" "$out/obj" "${flags[@]}"
core=()
for f in "$root"/cpp/src/*/*.cpp; do core+=("$out/obj/$(basename "$f" .cpp).o"); done
max_len_of() {
  case $1 in
    p3p) echo 256 ;;
    batch) echo 4096 ;;
    dataset) echo 4800 ;;
    robust) echo 1024 ;;
    *) return 1 ;;
  esac
}
for harness in "${harnesses[@]}"; do
  max_len_of "$harness" >/dev/null || { echo "unknown harness $harness"; exit 1; }
  src=("${core[@]}")
  [ "$harness" = batch ] && src+=("$out/obj/lambdatwist_wasm.o")
  "$CXX" "${flags[@]}" "$out/obj/fuzz_$harness.o" "${src[@]}" -o "$out/fuzz_$harness"
done

# One harness's run; its report goes to $out/<harness>.result, its last line "fuzz PASS|FAIL".
run_one() {
  local harness=$1 max_len work committed seeded
  max_len=$(max_len_of "$harness")
  # Each run starts from a fresh copy of the committed corpus (what a run adds is kept in
  # $work until the next run), so that runs with the fixed seed start alike; FUZZ_KEEP_CORPUS=1
  # keeps growing the previous run's corpus instead.
  work="$out/corpus_$harness"
  [ "${FUZZ_KEEP_CORPUS:-0}" = 1 ] || rm -rf "$work"
  mkdir -p "$work"
  cp -n "$here/corpus/$harness/"* "$work/"
  committed=$(find "$here/corpus/$harness" -type f ! -empty | wc -l)  # libFuzzer skips empty files
  if "$out/fuzz_$harness" "$work" -seed=1 -max_total_time="$seconds" -print_final_stats=1 -max_len="$max_len" \
       -artifact_prefix="$out/$harness-" 2> "$out/$harness.log"; then
    grep -E "stat::number_of_executed_units|stat::average_exec_per_sec" "$out/$harness.log" | sed "s/^/$harness: /"
    seeded=$(sed -n 's/.*INFO: seed corpus: files: \([0-9]*\) .*/\1/p' "$out/$harness.log" | head -1)
    if [ "${FUZZ_KEEP_CORPUS:-0}" != 1 ] && [ "$seeded" != "$committed" ]; then
      echo "fuzz FAIL $harness (started from ${seeded:-?} corpus files, not the $committed committed ones)"
      return
    fi
    echo "$harness: started from the $committed committed (non-empty) corpus files"
    echo "fuzz PASS $harness"
  else
    tail -40 "$out/$harness.log"
    echo "fuzz FAIL $harness (input in $out/$harness-*)"
  fi
}

# Two harnesses at a time (one per core), each for the full $seconds; reports in the given order.
for ((k = 0; k < ${#harnesses[@]}; k += 2)); do
  for harness in "${harnesses[@]:k:2}"; do run_one "$harness" > "$out/$harness.result" 2>&1 & done
  wait
done
failed=0
for harness in "${harnesses[@]}"; do
  cat "$out/$harness.result"
  tail -1 "$out/$harness.result" | grep -q "^fuzz PASS $harness$" || failed=1
done
exit "$failed"
