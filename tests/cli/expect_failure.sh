#!/usr/bin/env bash
# expect_failure.sh <regex> <command...>: passes when the command exits non-zero without
# crashing (exit code below 128, no abort) and its stderr matches <regex>.
pattern="$1"; shift
err="$("$@" 2>&1 >/dev/null)"; code=$?
echo "exit code $code; stderr: $err"
if [[ $code -eq 0 ]]; then echo "FAIL: expected a non-zero exit"; exit 1; fi
if [[ $code -ge 128 ]]; then echo "FAIL: the command crashed (signal $((code - 128)))"; exit 1; fi
if [[ "$err" == *"terminate called"* ]]; then echo "FAIL: uncaught exception"; exit 1; fi
if ! grep -Eq -- "$pattern" <<<"$err"; then echo "FAIL: stderr does not match '$pattern'"; exit 1; fi
echo "ok"
