#!/bin/bash
# What the single-solve p3p() costs without the work this project adds to the paper's algorithm:
# bench/experiments/strip-extras.patch, each build switching on more of it (no quaternion; no
# output checks; no input checks; t from x1 alone). The stripped builds are measurements only:
# they drop checks the tests require.
# usage: scripts/cost-of-extras.sh [rounds]   (default 5; ~2 minutes)
root=$(cd "$(dirname "$0")/.." && pwd)
exec "$root/scripts/variant-costs.sh" "$root/bench/experiments/strip-extras.patch" "${1:-5}" as-shipped= \
  no-quaternion=-DLEAN_Q "no-output-checks=-DLEAN_Q -DLEAN_CHK" "no-input-checks=-DLEAN_Q -DLEAN_CHK -DLEAN_PREP" \
  "one-point-t=-DLEAN_Q -DLEAN_CHK -DLEAN_PREP -DLEAN_T"
