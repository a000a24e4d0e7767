#!/usr/bin/env bash
# lambdatwist-native end to end: generate, accuracy and bench, text and JSON, files and streams.
set -euo pipefail
tool="$1"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$tool" generate --dataset narrow --samples 5000 --seed 3 --output "$work/narrow.bin" 2>/dev/null
[ "$(stat -c %s "$work/narrow.bin")" = $((5000 * 240)) ] || fail "file size"

# The file and the generated stream with the same seed give identical reports.
from_file=$("$tool" accuracy --input "$work/narrow.bin" --json)
from_stream=$("$tool" accuracy --dataset narrow --samples 5000 --seed 3 --json)
strip() { sed -e 's/"input":"[^"]*",//' -e 's/"dataset":"[^"]*","seed":[0-9]*,//'; }
[ "$(echo "$from_file" | strip)" = "$(echo "$from_stream" | strip)" ] || fail "file vs stream: $from_file / $from_stream"

json=$("$tool" accuracy --dataset generic --samples 20000 --seed 1 --json)
for key in samples successes failures mean_solutions unique duplicates invalid error_percentiles; do
  echo "$json" | grep -q "\"$key\":" || fail "missing key $key in $json"
done
echo "$json" | grep -q '"samples":20000,' || fail "samples in $json"
echo "$json" | grep -q '"failures":0,' || fail "failures in $json"
echo "$json" | grep -q '"duplicates":0,' || fail "duplicates in $json"
echo "$json" | grep -q '"invalid":0,' || fail "invalid in $json"
python3 -c 'import json,sys; json.loads(sys.argv[1])' "$json" || fail "invalid JSON: $json"

bench=$("$tool" bench --input "$work/narrow.bin" --repeat 3 --json)
python3 -c 'import json,sys; d=json.loads(sys.argv[1]); assert d["samples"]==5000 and d["repeat"]==3 and 0 < d["min_ns"] <= d["median_ns"] <= d["max_ns"] and d["mean_ns"] > 0, d' "$bench" || fail "bench: $bench"

quat=$("$tool" quaternion --dataset generic --samples 2000 --json)
python3 -c 'import json,sys; d=json.loads(sys.argv[1]); assert [m["name"] for m in d["methods"]]==["rotation","correspondences"] and all(m["max_rad"] < 1e-6 for m in d["methods"]), d' "$quat" || fail "quaternion: $quat"

"$tool" accuracy --dataset generic --samples 100 | grep -q '^failures' || fail "text output"

# The PnP bench scenario: a trial file of the stated size, and the estimator on it (JSON rows).
"$tool" pnp-generate --case 4 --trials 7 --seed 2 --output "$work/planar.trials"
[ "$(stat -c %s "$work/planar.trials")" = $((7 * (12 + 6 * 50) * 8)) ] || fail "pnp trial file size"
pnp=$("$tool" bench-pnp --case 4 --input "$work/planar.trials" --output "$work/planar.estimates" --json)
[ "$(stat -c %s "$work/planar.estimates")" = $((7 * (14 + 50) * 8)) ] || fail "pnp estimate file size"
python3 -c 'import json,sys; d=json.loads(sys.argv[1]); r=d["cases"][0]["rows"][0]; assert d["cases"][0]["name"].startswith("planar") and r["trials"]==7 and 0 <= r["success"] <= 1 and r["median_ms"] > 0, d' "$pnp" || fail "bench-pnp: $pnp"

# The square-marker scenario: 20 float64 per trial, the same markers at every sigma (R, t: the
# first 12 values of each trial), other pixels.
"$tool" marker-generate --trials 5 --seed 3 --sigma 0 --output "$work/m0.trials"
"$tool" marker-generate --trials 5 --seed 3 --sigma 1 --output "$work/m1.trials"
[ "$(stat -c %s "$work/m1.trials")" = $((5 * 20 * 8)) ] || fail "marker trial file size"
python3 -c 'import struct,sys; a,b=[struct.unpack("<100d", open(f,"rb").read()) for f in sys.argv[1:]]; assert all(a[20*k:20*k+12]==b[20*k:20*k+12] and a[20*k+12:20*k+20]!=b[20*k+12:20*k+20] for k in range(5))' \
  "$work/m0.trials" "$work/m1.trials" || fail "marker-generate: sigma changes the markers"
marker=$("$tool" bench-marker --trials 6 --json)
python3 -c 'import json,sys; d=json.loads(sys.argv[1]); assert [s["sigma"] for s in d["sigmas"]]==[0,0.3,1] and all(len(s["rows"])==4 and s["rows"][3]["name"].startswith("bound:") and all(r["trials"]==6 and 0<=r["flip_rate"]<=1 and r["median_us"]>0 for r in s["rows"]) for s in d["sigmas"]) and all(r["flips"]==0 and r["within"]==6 for r in d["sigmas"][0]["rows"]), d' "$marker" || fail "bench-marker: $marker"

calib=$("$tool" bench-calib --trials 4 --json)
python3 -c 'import json,sys; d=json.loads(sys.argv[1]); assert [(c["target"],c["views"],c["sigma"]) for c in d["cases"]]==[("marker",12,0.3),("marker",12,1),("chessboard",10,0.3),("chessboard",10,1)] and all(c["report"]["trials"]==4 and c["report"]["median_ms"]>0 and c["report"]["median_ray_px"]<20 for c in d["cases"]), d' "$calib" || fail "bench-calib: $calib"
"$tool" bench-calib --trials 1 --distortion k9 >/dev/null 2>&1 && fail "bench-calib accepted --distortion k9"
# --oracle: calibrate_camera's row and the three fits that know part of the truth, per case.
oracle=$("$tool" bench-calib --oracle --trials 3)
[ "$(grep -c 'oracle: focal' <<<"$oracle")" = 12 ] && [ "$(grep -c 'calibrate_camera' <<<"$oracle")" = 4 ] || fail "bench-calib --oracle: $oracle"
"$tool" bench-calib --oracle --json --trials 1 >/dev/null 2>&1 && fail "bench-calib accepted --oracle --json"
# calib-generate then calib-run: status ok; a truncated input is exit 2.
"$tool" calib-generate --case 0 --trials 1 --seed 2 --output "$work/c.in"
"$tool" calib-run --input "$work/c.in" --output "$work/c.out"
python3 -c 'import struct,sys; b=open(sys.argv[1],"rb").read(); v=struct.unpack("<%dd" % (len(b)//8), b); assert len(v)==1+25+12*21 and v[0]==0 and v[1]>0, v[:3]' "$work/c.out" || fail "calib-run output"
# calib-score: the true camera (the file's last 9 values) as the estimate scores as exact.
python3 -c 'import struct,sys; b=open(sys.argv[1],"rb").read(); v=struct.unpack("<%dd" % (len(b)//8), b); open(sys.argv[2],"wb").write(struct.pack("<11d", 1, *v[-9:], 0.5))' "$work/c.in" "$work/c.est"
score=$("$tool" calib-score --input "$work/c.in" --estimates "$work/c.est" --json)
python3 -c 'import json,sys; d=json.loads(sys.argv[1]); assert d["trials"]==1 and d["failures"]==0 and d["median_ray_px"]<1e-9 and d["median_ms"]==0.5, d' "$score" || fail "calib-score: $score"
head -c 200 "$work/c.in" > "$work/c.short"
"$tool" calib-run --input "$work/c.short" --output "$work/c.out2" 2>/dev/null && fail "calib-run accepted a truncated file"

# track-run: per frame the status and the marker_track_result (1 + 96 float64), every status ok on
# a generated file (times increase), the same bytes twice; the options change them.
"$tool" track-generate --sequences 2 --seed 3 --sigma 0.5 --output "$work/t.seq"
"$tool" track-run --input "$work/t.seq" --output "$work/t.run"
"$tool" track-run --input "$work/t.seq" --output "$work/t.run2"
"$tool" track-run --input "$work/t.seq" --output "$work/t.run3" --corner-sigma 0.5
[ "$(stat -c %s "$work/t.run")" = $((2 * 300 * 97 * 8)) ] || fail "track-run file size"
cmp -s "$work/t.run" "$work/t.run2" || fail "track-run: two runs differ"
cmp -s "$work/t.run" "$work/t.run3" && fail "track-run: --corner-sigma changes nothing"
python3 -c 'import struct,sys; b=open(sys.argv[1],"rb").read(); v=struct.unpack("<%dd" % (len(b)//8), b); assert all(v[97*k]==0 for k in range(600)), "statuses"' "$work/t.run" || fail "track-run: a status not ok"

# solve: every path writes the same bytes, the batch path also with the SSE2 loop forced
# (LAMBDATWIST_FORCE_SSE2=1), and bench --path batch then says sse2.
"$tool" generate --dataset near-degenerate --samples 5001 --seed 4 --output "$work/nd.bin" 2>/dev/null
for input in narrow nd; do
  "$tool" solve --input "$work/$input.bin" --output "$work/$input.single" --path single
  "$tool" solve --input "$work/$input.bin" --output "$work/$input.batch" --path batch
  LAMBDATWIST_FORCE_SSE2=1 "$tool" solve --input "$work/$input.bin" --output "$work/$input.sse2" --path batch
  "$tool" solve --input "$work/$input.bin" --output "$work/$input.bscalar" --path batch-scalar
  for p in batch sse2 bscalar; do cmp -s "$work/$input.single" "$work/$input.$p" || fail "solve $input: --path $p differs from single"; done
done
isa_of() { python3 -c 'import json,sys; print(json.loads(sys.argv[1])["isa"])' "$1"; }
isa=$(isa_of "$(LAMBDATWIST_FORCE_SSE2=1 "$tool" bench --input "$work/narrow.bin" --repeat 1 --path batch --json)")
case $(uname -m) in
  x86_64) [ "$isa" = sse2 ] || fail "LAMBDATWIST_FORCE_SSE2=1: isa $isa" ;;
esac

# Bad arguments: exit code 2 and a message, never a crash.
for args in "accuracy --dataset nope" "accuracy --samples -4" "generate --samples 10" "frobnicate" \
            "accuracy --input $work/missing.bin" "bench --cubic sideways" "bench-pnp --case 5" \
            "pnp-generate --trials 3" "bench-pnp --output $work/x.est" "bench-pnp --case 0 --input $work/narrow.bin" \
            "marker-generate --trials 3" "marker-generate --sigma -1 --output $work/x.m" "marker-generate --sigma nope --output $work/x.m" \
            "track-run --input $work/t.seq" "track-run --input $work/missing.seq --output $work/x.r" \
            "track-run --input $work/narrow.bin --output $work/x.r" \
            "track-run --input $work/t.seq --output $work/x.r --switch-penalty nope"; do
  set +e
  msg=$("$tool" $args 2>&1 >/dev/null)
  code=$?
  set -e
  [ "$code" = 2 ] || fail "'$args' exited $code"
  [ -n "$msg" ] || fail "'$args' printed no message"
done
head -c 1000 "$work/narrow.bin" > "$work/bad.bin"
set +e; "$tool" accuracy --input "$work/bad.bin" 2>"$work/err"; code=$?; set -e
[ "$code" = 2 ] && grep -q "not a multiple of 240" "$work/err" || fail "truncated file: $code $(cat "$work/err")"
echo "tool test passed"
