#!/usr/bin/env bash
# failed_runs_leave_nothing.sh <trafficloc> <scratch dir> [<dataset> <not-a-model file>]: commands
# that fail leave no partial output behind, and never remove what was there before.
set -u
cli="$1"; t="$2"; data="${3:-}"; not_a_model="${4:-}"
rm -rf "$t"; mkdir -p "$t"
fail() { echo "FAIL: $*"; exit 1; }
run() {  # run <expected exit code> <command...>
  local want="$1"; shift
  "$@" >/dev/null 2>"$t/stderr"; local code=$?
  echo "$* -> exit $code: $(cat "$t/stderr")"
  [[ $code -eq $want ]] || fail "expected exit code $want"
}

# synth --only with an unknown intersection: no dataset folder, no dataset.json.
run 2 "$cli" synth --preset small --only unknown_01 --quiet --out "$t/fresh/dataset"
grep -q "unknown_01" "$t/stderr" || fail "the message does not name unknown_01"
[[ ! -e "$t/fresh" ]] || fail "synth left $(find "$t/fresh")"
mkdir "$t/empty"
run 2 "$cli" synth --preset small --only old_town_01,unknown_01 --quiet --out "$t/empty"
[[ -d "$t/empty" && -z "$(ls -A "$t/empty")" ]] || fail "synth left $(ls -A "$t/empty") in an existing empty folder"
# --overwrite on a folder that is not a dataset: refused, and the folder stays as it was.
mkdir "$t/foreign"; echo "keep me" >"$t/foreign/notes.txt"
run 1 "$cli" synth --preset small --overwrite --quiet --out "$t/foreign"
[[ "$(ls -A "$t/foreign")" == "notes.txt" && "$(cat "$t/foreign/notes.txt")" == "keep me" ]] ||
  fail "synth changed a folder that was not its own: $(ls -A "$t/foreign")"

# localize: an --overlay that cannot be written is refused before anything, --json is not written.
run 2 "$cli" localize --map "$t/none.pcd" --image "$t/none.png" --json "$t/result.json" --overlay "$t/no/such/folder/o.png"
[[ ! -e "$t/result.json" ]] || fail "localize wrote --json although it failed"

# train: a run that fails before its first checkpoint leaves no run folder.
if [[ -n "$data" ]]; then
  run 1 "$cli" train --data "$data" --out "$t/runs/new" --init "$not_a_model" --val-every 0 --threads 1 --quiet
  [[ ! -e "$t/runs" ]] || fail "train left $(find "$t/runs")"
  mkdir -p "$t/runs/existing"
  run 1 "$cli" train --data "$data" --out "$t/runs/existing" --init "$not_a_model" --val-every 0 --threads 1 --quiet
  [[ -d "$t/runs/existing" ]] || fail "train removed a run folder that existed before"
fi
rm -rf "$t"
echo "ok"
