#!/usr/bin/env bash
# Builds the libFuzzer harnesses (clang 14, libFuzzer + ASan + UBSan: CMakePresets.json's
# "sanitize" tree, build/asan, the one npm test's sanitizer suite builds) and runs each from its
# seed corpus in tests/fuzz/corpus/<harness>/, two at a time, with a fixed seed (FUZZ_SEED, default 1).
# Usage: run.sh --runs [HARNESS...]      (npm test: each harness a fixed number of inputs, runs_of
#                                          below: the same inputs on any machine and every run)
#        run.sh [SECONDS] [HARNESS...]   (time-bounded, default 60 s: long.sh's long runs)
#                                         (harnesses: p3p batch dataset robust tracker calibration;
#                                          default all)
#        run.sh --build [HARNESS...]     (builds them, runs nothing: long.sh, before its runs)
#        run.sh --list                   (prints the harnesses: long.sh's default)
# FUZZ_BUILD (default build/asan) is the CMake tree (configured with the preset if new);
# FUZZ_PREBUILT=1 skips the build step. FUZZ_OUT (default build/fuzz) holds each run's corpus (a
# fresh copy of the committed one plus what the run found; FUZZ_KEEP_CORPUS=1 keeps growing it
# across runs), the logs and any crash input. Prints each harness's execs and
# "fuzz PASS|FAIL <harness>"; exits non-zero if any failed.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
all=()  # a harness a file fuzz_<name>.cpp here (as tests/fuzz/CMakeLists.txt builds them)
for f in "$here"/fuzz_*.cpp; do n=${f##*/fuzz_}; all+=("${n%.cpp}"); done
if [ "${1:-}" = --list ]; then echo "${all[@]}"; exit 0; fi
root=$(cd "$here/../.." && pwd)
build_only=0
fixed_runs=0
if [ "${1:-}" = --build ]; then build_only=1; shift
elif [ "${1:-}" = --runs ]; then fixed_runs=1; shift
else seconds=${1:-60}; shift || true; fi
seed=${FUZZ_SEED:-1}
harnesses=("$@")
[ ${#harnesses[@]} -gt 0 ] || harnesses=("${all[@]}")
for harness in "${harnesses[@]}"; do
  [ -f "$here/fuzz_$harness.cpp" ] || { echo "unknown harness $harness"; exit 1; }
done
build=${FUZZ_BUILD:-$root/build/asan}
out=${FUZZ_OUT:-$root/build/fuzz}
mkdir -p "$out"
if [ "${FUZZ_PREBUILT:-0}" != 1 ]; then
  command -v clang++-14 >/dev/null || { echo "clang++-14 not found (apt-get install -y clang-14)"; exit 1; }
  [ -f "$build/CMakeCache.txt" ] || cmake --preset sanitize -S "$root" -B "$build" > /dev/null
  cmake --build "$build" --target "${harnesses[@]/#/fuzz_}" > "$out/build.log" 2>&1 ||
    { tail -40 "$out/build.log"; echo "the harnesses did not build (log: $out/build.log)"; exit 1; }
fi
[ "$build_only" = 0 ] || exit 0
max_len_of() {
  case $1 in
    p3p) echo 256 ;;
    batch) echo 4096 ;;
    dataset) echo 4800 ;;
    robust) echo 1024 ;;
    tracker) echo 2048 ;;
    calibration) echo 4096 ;;
    *) return 1 ;;
  esac
}

# The fixed input counts of run.sh --runs (10-22 s per harness under ASan on a 2-core AMD EPYC):
# npm test's regression run over the same inputs each time; long.sh's timed runs search further.
runs_of() {
  case $1 in
    p3p) echo 650000 ;;
    batch) echo 30000 ;;
    dataset) echo 150000 ;;
    robust) echo 33000 ;;
    tracker) echo 1000 ;;
    calibration) echo 2500 ;;
    *) return 1 ;;
  esac
}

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
  # --runs: the same inputs on every machine and run. libFuzzer's choices must then depend on the
  # seed and the coverage alone: its corpus reloads and its input-length schedule also follow the
  # clock, and its table of compared values differs from run to run, so all three are off.
  local budget
  if [ "$fixed_runs" = 1 ]; then budget=(-runs="$(runs_of "$harness")" -reload=0 -len_control=0 -use_cmp=0)
  else budget=(-max_total_time="$seconds"); fi
  if "$build/tests/fuzz/fuzz_$harness" "$work" -seed="$seed" "${budget[@]}" -print_final_stats=1 -max_len="$max_len" \
       -artifact_prefix="$out/$harness-" 2> "$out/$harness.log"; then
    grep -E "stat::number_of_executed_units|stat::average_exec_per_sec" "$out/$harness.log" | sed "s/^/$harness: /"
    seeded=$(sed -n 's/.*INFO: seed corpus: files: \([0-9]*\) .*/\1/p' "$out/$harness.log" | head -1)
    if [ "${FUZZ_KEEP_CORPUS:-0}" != 1 ] && [ "$seeded" != "$committed" ]; then
      echo "fuzz FAIL $harness (started from ${seeded:-?} corpus files, not the $committed committed ones)"
      return
    fi
    echo "$harness: started from the $committed committed (non-empty) corpus files"
    # The corpus the run ends with, as one fingerprint (its files are named by their contents'
    # SHA-1): equal across runs exactly when libFuzzer made the same choices.
    echo "$harness: corpus fingerprint $(ls "$work" | LC_ALL=C sort | sha1sum | cut -c1-12) ($(ls "$work" | wc -l) files)"
    echo "fuzz PASS $harness"
  else
    tail -40 "$out/$harness.log"
    echo "fuzz FAIL $harness (input in $out/$harness-*)"
  fi
}

# Two harnesses at a time (one per core), the next one started as soon as either finishes;
# reports in the given order.
running=0
for harness in "${harnesses[@]}"; do
  if [ "$running" -ge 2 ]; then wait -n || true; running=$((running - 1)); fi
  run_one "$harness" > "$out/$harness.result" 2>&1 &
  running=$((running + 1))
done
wait
failed=0
for harness in "${harnesses[@]}"; do
  cat "$out/$harness.result"
  tail -1 "$out/$harness.result" | grep -q "^fuzz PASS $harness$" || failed=1
done
exit "$failed"
