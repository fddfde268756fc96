#!/usr/bin/env bash
# user_data_is_kept.sh <trafficloc> <scratch dir> <small dataset>: commands never replace what a
# user put there without being asked, and never hide missing data.
#   demo --force into a folder that holds the user's own dataset/: refused, the dataset intact;
#   synth preview onto an existing picture: refused without --force;
#   eval of a split that names an intersection whose folder is missing: an error naming it, or
#   with --allow-missing a loud line and a field in results.json.
set -u
cli="$1"; t="$2"; small="$3"
rm -rf "$t"; mkdir -p "$t"
fail() { echo "FAIL: $*"; exit 1; }
run() {  # run <expected exit code> <command...>
  local want="$1"; shift
  "$@" >"$t/stdout" 2>"$t/stderr"; local code=$?
  echo "$* -> exit $code: $(tail -n 3 "$t/stderr")"
  [[ $code -eq $want ]] || fail "expected exit code $want"
}

# demo --force: the user's dataset/ stays as it was.
mkdir -p "$t/mine/dataset"; echo '{"mine": true}' >"$t/mine/dataset/dataset.json"; echo "keep me" >"$t/mine/notes.txt"
run 2 "$cli" demo --out "$t/mine" --force --every 288
grep -q "did not write" "$t/stderr" || fail "the message does not say why"
[[ "$(cat "$t/mine/dataset/dataset.json")" == '{"mine": true}' && "$(cat "$t/mine/notes.txt")" == "keep me" ]] ||
  fail "demo --force changed the user's files"
[[ ! -e "$t/mine/demo.json" ]] || fail "demo left its marker in a folder it refused"

# synth preview: an existing picture is not overwritten without --force.
mkdir -p "$t/preview"; echo "my picture" >"$t/preview/old_town_02.png"
run 2 "$cli" synth preview "$small" --only old_town_02 --out "$t/preview"
grep -q "old_town_02.png exists (use --force to overwrite)" "$t/stderr" || fail "the message does not name the picture"
[[ "$(cat "$t/preview/old_town_02.png")" == "my picture" ]] || fail "synth preview overwrote the picture"
run 0 "$cli" synth preview "$small" --only old_town_02 --out "$t/preview" --force --images 1
[[ "$(head -c 4 "$t/preview/old_town_02.png" | tail -c 3)" == "PNG" ]] || fail "--force did not write the picture"

# eval: a split listing an intersection that is not there.
mkdir -p "$t/partial"
ln -s "$small/old_town_01" "$t/partial/old_town_01"
sed '/"T1-T7": \[/a\    "village_09",' "$small/dataset.json" >"$t/partial/dataset.json"
grep -q '"village_09"' "$t/partial/dataset.json" || fail "could not edit the fixture's dataset.json"
run 1 "$cli" eval --data "$t/partial" --split T1-T7 --every 8 --threads 1 --quiet
grep -q "1 of the 2 intersections of split 'T1-T7' are missing" "$t/stderr" || fail "eval does not say what is missing"
grep -q "village_09" "$t/stderr" || fail "eval does not name the missing intersection"
run 0 "$cli" eval --data "$t/partial" --split T1-T7 --every 8 --threads 1 --quiet --allow-missing --out "$t/eval"
grep -q "WARNING: split T1-T7 covers only the intersections present: village_09 missing" "$t/stderr" ||
  fail "eval --allow-missing is silent about the missing intersection"
grep -q '"missing_intersections"' "$t/eval/results.json" && grep -q '"village_09"' "$t/eval/results.json" ||
  fail "results.json does not list the missing intersection"
grep -q "incomplete" "$t/eval/results.md" || fail "results.md does not say the split is incomplete"
rm -rf "$t"
echo ok
