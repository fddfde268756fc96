#!/usr/bin/env bash
# eval_compare.sh <trafficloc> <work folder>: `eval compare` on two hand-written eval folders:
# the table's numbers, the JSON, and the refusals (a missing folder, no split in common, a
# corrupt CSV).
set -u
cli="$1"; work="$2"
rm -rf "$work"; mkdir -p "$work/a" "$work/b" "$work/c"
header="intersection,image,ok,rre_euler_deg,rre_geodesic_deg,rte_m,centre_error_m,verdict"
printf '%s\nx,0,1,2,1,0.5,0.5,ok\nx,1,1,12,8,0.5,0.5,ok\nx,2,0,,,,,failed\nx,3,1,4,3,1.5,1.5,ok\n' "$header" >"$work/a/images_val.csv"
printf '%s\nx,0,1,3,2,0.5,0.5,ok\nx,1,1,5,4,0.5,0.5,ok\nx,2,1,4,3,2.5,2.5,ok\nx,3,1,4,3,1.5,1.5,ok\n' "$header" >"$work/b/images_val.csv"
fail() { echo "FAIL: $*"; exit 1; }
out="$("$cli" eval compare "$work/a" "$work/b" --bootstrap 200)" || fail "compare exited $?"
echo "$out"
[[ "$out" == *"val: 4 images in both"* ]] || fail "no image count"
[[ "$out" == *"| RR (%) | 50.0 | 100.0 | +50.0 | images only A registers 0, only B 2 |"* ]] || fail "RR row"
[[ "$out" == *"| median RRE euler (deg) | 4.000 | 4.000 | +0.000 |"* ]] || fail "RRE row"
[[ "$out" == *"better 1, worse 1, unchanged 1"* ]] || fail "per-image counts"
json="$("$cli" eval compare "$work/a" "$work/b" --json --bootstrap 50)" || fail "json exited $?"
[[ "$json" == *'"registered_only_b": 2'* ]] || fail "json: $json"
"$cli" eval compare "$work/a" "$work/none" >/dev/null 2>"$work/err" && fail "a missing folder was accepted"
grep -q "no such folder" "$work/err" || fail "missing folder message: $(cat "$work/err")"
"$cli" eval compare "$work/a" "$work/c" >/dev/null 2>"$work/err" && fail "no common split was accepted"
grep -q "no images_<split>.csv in both" "$work/err" || fail "no common split message: $(cat "$work/err")"
printf '%s\nx,0,1,2,1\n' "$header" >"$work/c/images_val.csv"
"$cli" eval compare "$work/a" "$work/c" >/dev/null 2>"$work/err" && fail "a corrupt CSV was accepted"
grep -q "images_val.csv:2: 5 fields" "$work/err" || fail "corrupt CSV message: $(cat "$work/err")"
echo ok
