#!/usr/bin/env bash
# The long fuzz runs: every harness at once for $1 seconds (default 1800) under nice -n 19,
# each in build/fuzz-long/<harness>/ (log: <harness>.log there; summary: build/fuzz-long/<harness>.out).
# Usage: [FUZZ_SEED=N] long.sh [SECONDS] [HARNESS...]   (FUZZ_SEED: a new seed, default 1)
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
seconds=${1:-1800}
shift || true
harnesses=("$@")
[ ${#harnesses[@]} -gt 0 ] || read -r -a harnesses <<< "$(bash "$here/run.sh" --list)"
mkdir -p "$root/build/fuzz-long"
# One build (build/asan) before the runs, which then share its binaries.
FUZZ_OUT="$root/build/fuzz-long" bash "$here/run.sh" --build "${harnesses[@]}" || exit 1
for h in "${harnesses[@]}"; do
  FUZZ_PREBUILT=1 FUZZ_OUT="$root/build/fuzz-long/$h" nice -n 19 bash "$here/run.sh" "$seconds" "$h" > "$root/build/fuzz-long/$h.out" 2>&1 &
done
wait
grep -H . "$root"/build/fuzz-long/*.out
