#!/usr/bin/env bash
# p3p() of an earlier revision (A) against this tree's (B), in one process with their passes
# interleaved: bash scripts/ab-native.sh REV [rounds=201] [dataset ...] [--batch] (default
# generic; --batch times p3p_batch() instead, on the CPU's instruction set).
# Both builds' p3p.cpp, p3p_batch.cpp and pose.cpp are compiled with the library's flags, A's
# namespace renamed, and linked with this tree's evaluation library for the datasets (npm run
# build:native first).
# It checks that A and B return the same poses bit for bit, then prints B/A, the median over
# rounds of the ratio within a round. A maintainer's tool: not shipped, not run by the tests.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
rev="${1:?usage: bash scripts/ab-native.sh REV [rounds] [dataset ...] [--batch]}"
shift
lib="$root/build/native/cpp"
[[ -f "$lib/liblambdatwist_eval.a" ]] || { echo "run npm run build:native first" >&2; exit 2; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
git -C "$root" archive "$rev" cpp | tar -x -C "$work"
flags=(-O3 -DNDEBUG -ffp-contract=off -fno-math-errno -fno-trapping-math -Wno-psabi -DEIGEN_DONT_VECTORIZE
  -isystem /usr/include/eigen3)
src="$root/scripts/ab-native"
build() {  # build TREE PREFIX [extra flags]
  local tree="$1" prefix="$2"
  shift 2
  mkdir -p "$work/$prefix"
  for f in p3p/p3p.cpp p3p/p3p_batch.cpp pose.cpp; do
    g++ "${flags[@]}" "$@" -I"$tree/src" -I"$tree/include" -c "$tree/src/$f" -o "$work/$prefix/$(basename "$f" .cpp).o" &
  done
  g++ "${flags[@]}" "$@" -DAB_PREFIX="$prefix" -I"$tree/include" -c "$src/runner.cpp" -o "$work/$prefix/runner.o" &
  wait
}
build "$work/cpp" a -Dlambdatwist=lambdatwist_a
build "$root/cpp" b
g++ "${flags[@]}" -I"$root/cpp/include" -c "$src/main.cpp" -o "$work/main.o"
g++ -o "$work/ab-native" "$work/main.o" "$work"/a/*.o "$work"/b/*.o "$lib/liblambdatwist_eval.a" "$lib/liblambdatwist.a"
echo "A = $(git -C "$root" rev-parse --short "$rev"), B = this tree; load $(cut -d' ' -f1-3 /proc/loadavg)"
"$work/ab-native" "${@:-201}"
