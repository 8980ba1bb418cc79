#!/usr/bin/env bash
# kill_resume.sh SGCAL SCENE WORKDIR [SEED]
# `kill -9` at seeded random moments during render, detect, simulate and run;
# then the same command again. It must finish, give the same bytes as an
# uninterrupted run, and leave no partial or stray file beside its output
# (docs/output-folders.md).
set -u
sgcal=$1; scene=$2; work=$3; seed=${4:-1}
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }

# The command lines, each writing OUT (a folder, or obs.json for detect).
declare -A cmd
cmd[render]="-q render --scene $scene --shading flat --samples 2 --shots 2 --encoder-noise-um 3 --out OUT"
cmd[detect]="-q detect --dataset $work/ds --out OUT --overlay OUT.overlay"
cmd[simulate]="-q simulate --scene $scene --trials 16 --readings deg --methods paper,ml --out OUT --save-observations OUT.obs"
cmd[run]="-q run --scene $scene --shots 1 --samples 2 --out OUT"
"$sgcal" -q render --scene "$scene" --shading flat --samples 2 --out "$work/ds" >/dev/null || fail "the detect input"

# Seeded kill fractions of each command's uninterrupted duration.
fractions=$(awk -v s="$seed" 'BEGIN { srand(s); for (i = 0; i < 3; ++i) printf "%.3f ", 0.05 + 0.9 * rand() }')
total=0
for name in render detect simulate run; do
  ref="$work/$name/ref"; mkdir -p "$ref"
  line=${cmd[$name]//OUT/$ref/out}
  start=$(date +%s.%N)
  # shellcheck disable=SC2086
  "$sgcal" $line >/dev/null 2>&1 || fail "$name: the uninterrupted run failed"
  duration=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { print b - a }')
  k=0
  for f in $fractions; do
    k=$((k + 1))
    dir="$work/$name/kill$k"; mkdir -p "$dir"
    line=${cmd[$name]//OUT/$dir/out}
    delay=$(awk -v d="$duration" -v f="$f" 'BEGIN { printf "%.3f", d * f }')
    # shellcheck disable=SC2086
    "$sgcal" $line >/dev/null 2>&1 &
    pid=$!
    sleep "$delay"
    kill -9 "$pid" 2>/dev/null
    wait "$pid" 2>/dev/null
    # shellcheck disable=SC2086
    "$sgcal" $line >/dev/null 2>&1 || fail "$name: the run after kill -9 at ${delay} s failed"
    # The same bytes as the uninterrupted run (paths inside are relative to the output).
    diff -r -q "$ref" "$dir" >/dev/null || { diff -r -q "$ref" "$dir" | head -5; fail "$name: killed at ${delay} s then rerun differs from the uninterrupted run"; }
    # Nothing beside the outputs: no staging folder, no temporary file.
    stray=$(ls -A "$dir" | grep -vxE 'out|out\.overlay|out\.obs' || true)
    [ -z "$stray" ] || fail "$name: killed at ${delay} s, rerun left beside its output: $stray"
    total=$((total + 1))
  done
  echo "$name: uninterrupted ${duration%.*} s; killed at fractions $fractions then rerun: identical, nothing stray"
done
echo "kill -9 then rerun: $total cases identical to uninterrupted runs"
