#!/usr/bin/env bash
# lambdatwist-peers end to end: both solvers through the core's scorer, the seeded search, the
# interleaved bench. PoseLib's Ding et al. is the peer (compiled into this tool only).
set -euo pipefail
tool="$1"
fail() { echo "FAIL: $*" >&2; exit 1; }

# lambdatwist loses no pose on exact input and fails no more often than PoseLib (measured at
# 1e6: extreme-depth 53 vs 1,221, near-degenerate 7 vs 15,977, narrow-far 4,849 vs 21,063).
for d in extreme-depth near-degenerate narrow-far generic; do
  json=$("$tool" accuracy --dataset "$d" --samples 20000 --seed 2)
  python3 - "$json" <<'PY' || fail "$d: $json"
import json, sys
r = json.loads(sys.argv[1])
lt, pl = r["lambdatwist"], r["poselib"]
assert r["samples"] == 20000
assert lt["no_solution"] == 0, lt
assert lt["failures"] <= pl["failures"] and lt["scale_free_failures"] <= pl["scale_free_failures"], r
assert lt["duplicates"] == 0 and lt["invalid"] == 0, lt
assert abs(lt["mean_solutions"] - pl["mean_solutions"]) < 0.01, r
PY
done

# The search is seeded: the same arguments give the same family and counts.
a=$("$tool" search --seed 3 --candidates 4 --samples 300 --json)
b=$("$tool" search --seed 3 --candidates 4 --samples 300 --json)
[ "$a" = "$b" ] || fail "search not reproducible: $a / $b"
python3 -c 'import json,sys; d=json.loads(sys.argv[1]); assert d["candidates"]==8 and set(d["family"])=={"fov","window","z_near","depth_ratio","far_ratio","line_offset"}, d' "$a" || fail "search: $a"

# The bench: positive medians, their ratio, and no pathological cost (an order of magnitude
# above the measured ~1.3; a per-call allocation or a copy of the set would cross it).
bench=$("$tool" bench --dataset generic --samples 20000 --passes 3 --json)
python3 -c '
import json, sys
d = json.loads(sys.argv[1])
assert d["passes"] == 3 and d["lambdatwist_median_ns"] > 0 and d["poselib_median_ns"] > 0, d
assert abs(d["ratio"] - d["lambdatwist_median_ns"] / d["poselib_median_ns"]) < 1e-3, d
assert d["ratio"] < 10, d
assert 0 < d["paired_ratio"] < 10, d' "$bench" || fail "bench: $bench"

"$tool" accuracy --dataset nope 2>/dev/null && fail "unknown dataset accepted"
"$tool" frobnicate 2>/dev/null && fail "unknown command accepted"
echo "peers: ok"
