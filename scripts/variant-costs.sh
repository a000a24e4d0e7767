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
# VARIANT_COSTS_PEERS=1 times each build against PoseLib's Ding et al. instead: every build's
# lambdatwist-peers (PoseLib from POSELIB_DIR, or the tree the native build found), one `bench --dataset generic --samples 1000000 --passes 9` per build and round, its
# ratio lambdatwist / Ding recorded (the machine's state, which moves both solvers, cancels in it).
# Also printed per build: its hot code, the distinct instructions of p3p() that run in at least
# half of the solves (callgrind --dump-instr), and the bytes of cache lines they span (both, like
# the instruction count, of lambdatwist-native, which calls p3p() with options).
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
peers=${VARIANT_COSTS_PEERS:-0}
poselib=${POSELIB_DIR:-$(sed -n "s/^POSELIB_DIR:PATH=//p" "$root/build/native/CMakeCache.txt" 2>/dev/null)}
targets=(lambdatwist-native)
if [ "$peers" = 1 ]; then
  [ -f "$poselib/PoseLib/solvers/p3p.cc" ] || { echo "variant-costs: no PoseLib tree at $poselib (set POSELIB_DIR)" >&2; exit 1; }
  targets+=(lambdatwist-peers)
fi
for k in "${!names[@]}"; do
  cmake -S "$work/src" -B "$work/b$k" -G Ninja -DCMAKE_BUILD_TYPE=Release -DLAMBDATWIST_BUILD_TESTS=OFF \
    -DPOSELIB_DIR="$poselib" -DCMAKE_CXX_FLAGS="${flags[$k]}" >/dev/null
  cmake --build "$work/b$k" --target "${targets[@]}" >/dev/null
done
tool() { echo "$work/b$1/cpp/lambdatwist-native"; }
# The timed data set (the peer tool makes its own).
[ "$peers" = 1 ] || "$(tool 0)" generate --dataset generic --samples 1000000 --seed 1 --output "$work/generic.bin" >/dev/null 2>&1

declare -A instr hot
for k in "${!names[@]}"; do
  valgrind --tool=callgrind --dump-instr=yes --callgrind-out-file="$work/cg.$k" --toggle-collect='lambdatwist::p3p(*' \
    "$(tool "$k")" bench --dataset generic --samples 100000 --seed 1 --repeat 1 --path single >/dev/null 2>"$work/vg.$k"
  instr[$k]=$(grep -o 'Collected : [0-9]*' "$work/vg.$k" | awk '{printf "%.0f", $3 / 100000}')
  # callgrind's instruction lines: an address (absolute, +/- relative or *), a source line, the
  # count; a call's line (after calls=) counts its callee's instructions too, so it is skipped.
  hot[$k]=$(python3 - "$work/cg.$k" 100000 <<'PY'
import collections, sys
count, last, after_call = collections.Counter(), 0, False
for line in open(sys.argv[1]):
    f = line.split()
    if not f:
        continue
    if f[0].startswith('calls='):
        after_call = True
        continue
    a = f[0]
    if a.startswith('0x'): last = int(a, 16)
    elif a[0] in '+-' and a[1:].isdigit(): last += int(a)
    elif a != '*': continue
    if after_call: after_call = False; continue
    if len(f) >= 3: count[last] += int(f[2])
hot = [a for a, c in count.items() if c >= int(sys.argv[2]) // 2]
print('%d instructions, %d bytes of lines' % (len(hot), 64 * len({a // 64 for a in hot})))
PY
)
done
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
for r in $(seq "$rounds"); do
  for k in "${!names[@]}"; do
    if [ "$peers" = 1 ]; then  # the ratio to Ding
      value=$("$work/b$k/cpp/lambdatwist-peers" bench --dataset generic --samples 1000000 --passes 9 --json | grep -o '"ratio":[0-9.]*' | cut -d: -f2)
    else  # ns per solve
      value=$("$(tool "$k")" bench --input "$work/generic.bin" --repeat 3 --json --path single | grep -o '"median_ns":[0-9.]*' | cut -d: -f2)
    fi
    echo "$r $k $value" >>"$work/times"
  done
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
[ -n "${VARIANT_COSTS_TIMES:-}" ] && cp "$work/times" "$VARIANT_COSTS_TIMES"  # round, build, ns (peers: ratio) per line
python3 - "$work/times" "$peers" "${names[@]}" <<'PY'
import statistics, sys
rows = [line.split() for line in open(sys.argv[1])]
names = sys.argv[3:]
t = {(int(r), int(k)): float(v) for r, k, v in rows}
rounds = sorted({r for r, _ in t})
peers = sys.argv[2] == '1'
unit = ('to_Ding', 'min') if peers else ('median_ns', 'min_ns')
print('%-18s %10s %8s %15s' % ('build', unit[0], unit[1], 'ratio to first'))
value = '%10.3f %8.3f' if peers else '%10.1f %8.1f'
for k, name in enumerate(names):
    v = [t[r, k] for r in rounds]
    q = [t[r, k] / t[r, 0] for r in rounds]
    print(('%-18s ' + value + ' %15.3f') % (name, statistics.median(v), min(v), statistics.median(q)))
PY
echo "instructions per solve; hot code:"
for k in "${!names[@]}"; do echo "  ${names[$k]} ${instr[$k]}; ${hot[$k]}"; done
