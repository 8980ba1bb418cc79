#!/usr/bin/env bash
# cli_test.sh EXPECTED_EXIT "TEXT" -- COMMAND...
# Runs COMMAND; passes when it exits with EXPECTED_EXIT and TEXT appears in its
# stdout or stderr (fixed string). Prints both on failure.
set -u
expected=$1; text=$2; shift 2; [ "$1" = "--" ] && shift
out=$(mktemp); err=$(mktemp)
"$@" >"$out" 2>"$err"; rc=$?
ok=1
[ "$rc" -eq "$expected" ] || { echo "exit code: expected $expected, got $rc"; ok=0; }
grep -qF -- "$text" "$out" "$err" || { echo "output: expected to contain '$text'"; ok=0; }
if [ $ok -eq 0 ]; then echo "--- stdout"; head -40 "$out"; echo "--- stderr"; cat "$err"; fi
rm -f "$out" "$err"
[ $ok -eq 1 ]
