#!/bin/bash
# Instructions and time per solve of p3p() for builds of the committed sources with a patch
# applied, one build per set of compiler flags (the patch's blocks are #ifdef'd: with no flag the
# code is the shipped code). Prints per build: instructions per solve (callgrind, p3p() alone,
# 10^5 generic samples, seed 1), the median and min over `rounds` of the median time per solve
# (10^6 generic samples, 3 timed passes; the builds interleaved in every round: A B C A B C ...),
# and the median of the per-round ratios to the first build. The load average is printed before
# and after: time only on a quiet machine. The patched builds are measurements only.
# usage: scripts/variant-costs.sh PATCH ROUNDS NAME=FLAGS [NAME=FLAGS ...]
# (VARIANT_COSTS_TIMES=FILE keeps every round's times.)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
patch=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
rounds=$2
shift 2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
command -v valgrind >/dev/null || { echo "variant-costs: valgrind is not installed (apt-get install -y valgrind)" >&2; exit 1; }

mkdir "$work/src" && git -C "$root" archive HEAD | tar -x -C "$work/src"
(cd "$work/src" && git apply "$patch")

names=() flags=()
for arg in "$@"; do names+=("${arg%%=*}"); flags+=("${arg#*=}"); done
for k in "${!names[@]}"; do
  cmake -S "$work/src" -B "$work/b$k" -G Ninja -DCMAKE_BUILD_TYPE=Release -DLAMBDATWIST_BUILD_TESTS=OFF \
    -DCMAKE_CXX_FLAGS="${flags[$k]}" >/dev/null
  cmake --build "$work/b$k" --target lambdatwist-native >/dev/null
done
tool() { echo "$work/b$1/cpp/lambdatwist-native"; }
"$(tool 0)" generate --dataset generic --samples 1000000 --seed 1 --output "$work/generic.bin" >/dev/null 2>&1

declare -A instr
for k in "${!names[@]}"; do
  valgrind --tool=callgrind --callgrind-out-file="$work/cg.$k" --toggle-collect='lambdatwist::p3p(*' \
    "$(tool "$k")" bench --dataset generic --samples 100000 --seed 1 --repeat 1 --path single >/dev/null 2>"$work/vg.$k"
  instr[$k]=$(grep -o 'Collected : [0-9]*' "$work/vg.$k" | awk '{printf "%.0f", $3 / 100000}')
done
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
for r in $(seq "$rounds"); do
  for k in "${!names[@]}"; do
    ns=$("$(tool "$k")" bench --input "$work/generic.bin" --repeat 3 --json --path single | grep -o '"median_ns":[0-9.]*' | cut -d: -f2)
    echo "$r $k $ns" >>"$work/times"
  done
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
[ -n "${VARIANT_COSTS_TIMES:-}" ] && cp "$work/times" "$VARIANT_COSTS_TIMES"  # round, build, ns per line
python3 - "$work/times" "${names[@]}" <<'PY'
import statistics, sys
rows = [line.split() for line in open(sys.argv[1])]
names = sys.argv[2:]
t = {(int(r), int(k)): float(ns) for r, k, ns in rows}
rounds = sorted({r for r, _ in t})
print('%-18s %10s %8s %15s' % ('build', 'median_ns', 'min_ns', 'ratio to first'))
for k, name in enumerate(names):
    v = [t[r, k] for r in rounds]
    q = [t[r, k] / t[r, 0] for r in rounds]
    print('%-18s %10.1f %8.1f %15.3f' % (name, statistics.median(v), min(v), statistics.median(q)))
PY
echo "instructions per solve:"
for k in "${!names[@]}"; do echo "  ${names[$k]} ${instr[$k]}"; done
