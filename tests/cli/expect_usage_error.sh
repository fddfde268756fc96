#!/usr/bin/env bash
# expect_usage_error.sh <text> <command...>: passes when the command rejects its command line:
# exit code 2, nothing on stdout, and exactly one line on stderr that contains <text> (the
# offending argument, as a literal string).
text="$1"; shift
out="$(mktemp)"
err="$("$@" 2>&1 >"$out")"; code=$?
stdout="$(cat "$out")"; rm -f "$out"
echo "exit code $code; stderr: $err"
if [[ $code -ne 2 ]]; then echo "FAIL: expected exit code 2"; exit 1; fi
if [[ -n "$stdout" ]]; then echo "FAIL: expected nothing on stdout, got: $stdout"; exit 1; fi
if [[ -z "$err" || "$err" == *$'\n'* ]]; then echo "FAIL: expected exactly one line on stderr"; exit 1; fi
if [[ "$err" != *"$text"* ]]; then echo "FAIL: stderr does not contain '$text'"; exit 1; fi
echo "ok"
