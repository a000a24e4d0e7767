#!/bin/bash
# What the single-solve p3p() costs without the work this project adds to the paper's algorithm:
# builds the library five times from the committed sources with
# bench/experiments/strip-extras.patch applied (its blocks are #ifdef'd: with no flag the code is
# the shipped code), each build switching on more of it, and prints
# instructions per solve (callgrind, p3p() alone, 2*10^4 generic samples) and the median time
# per solve over interleaved passes (10^6 generic samples, 3 timed passes each, `rounds` times).
# The stripped builds are measurements only: they drop checks the tests require.
# usage: scripts/cost-of-extras.sh [rounds]   (default 5; ~1.5 minutes)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
rounds=${1:-5}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
command -v valgrind >/dev/null || { echo "cost-of-extras: valgrind is not installed (apt-get install -y valgrind)" >&2; exit 1; }

mkdir "$work/src" && git -C "$root" archive HEAD | tar -x -C "$work/src"
(cd "$work/src" && git apply "$root/bench/experiments/strip-extras.patch")

names=(as-shipped no-quaternion no-output-checks no-input-checks one-point-t)
flags=("" "-DLEAN_Q" "-DLEAN_Q -DLEAN_CHK" "-DLEAN_Q -DLEAN_CHK -DLEAN_PREP" "-DLEAN_Q -DLEAN_CHK -DLEAN_PREP -DLEAN_T")
for k in "${!names[@]}"; do
  cmake -S "$work/src" -B "$work/b$k" -G Ninja -DCMAKE_BUILD_TYPE=Release -DLAMBDATWIST_BUILD_TESTS=OFF \
    -DCMAKE_CXX_FLAGS="${flags[$k]}" >/dev/null
  cmake --build "$work/b$k" --target lambdatwist-native >/dev/null
done
tool() { echo "$work/b$1/cpp/lambdatwist-native"; }
"$(tool 0)" generate --dataset generic --samples 1000000 --seed 1 --output "$work/generic.bin" >/dev/null 2>&1

declare -A instr times
for k in "${!names[@]}"; do
  valgrind --tool=callgrind --callgrind-out-file="$work/cg.$k" --toggle-collect='lambdatwist::p3p(*' \
    "$(tool "$k")" bench --dataset generic --samples 20000 --seed 1 --repeat 1 >/dev/null 2>"$work/vg.$k"
  instr[$k]=$(grep -o 'Collected : [0-9]*' "$work/vg.$k" | awk '{printf "%.0f", $3 / 20000}')
done
for r in $(seq "$rounds"); do
  for k in "${!names[@]}"; do
    ns=$("$(tool "$k")" bench --input "$work/generic.bin" --repeat 3 --json | grep -o '"median_ns":[0-9.]*' | cut -d: -f2)
    times[$k]="${times[$k]:-} $ns"
  done
done
printf "%-18s %14s %10s %16s\n" build instructions median_ns "time/as-shipped"
base=""
for k in "${!names[@]}"; do
  med=$(echo ${times[$k]} | tr ' ' '\n' | sort -g | awk '{v[NR]=$1} END {print v[int((NR+1)/2)]}')
  [ -z "$base" ] && base=$med
  printf '%-18s %14s %10s %16s\n' "${names[$k]}" "${instr[$k]}" "$med" "$(awk -v a="$med" -v b="$base" 'BEGIN {printf "%.3f", a / b}')"
done
