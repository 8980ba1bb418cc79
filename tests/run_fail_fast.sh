#!/usr/bin/env bash
# sgcal run fails fast and fails useful (issue 11):
#  1. lights: [] -> exit 2 before rendering, naming the file and 'lights'; no output folder;
#  2. an a priori model whose forward kinematics fails at a planned pose -> exit 1
#     "before rendering", in seconds; no output folder;
#  3. a run that fails after rendering (one explicit pose: the paper method's
#     base joints, eq. 8, need distances between poses) -> exit 1, and OUT keeps what was made:
#     dataset/, a_priori.yaml, failure.txt with the error and the log; the same
#     command again replaces it (it is the run's own output).
# usage: run_fail_fast.sh SGCAL SCENE.yaml WORKDIR
set -euo pipefail
sgcal=$1 scene=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

# 1. No light.
awk '/^lights:/{print "lights: []"; skip=1; next} skip && /^[a-z]/{skip=0} !skip' "$scene" > "$work/dark.yaml"
set +e; "$sgcal" run --scene "$work/dark.yaml" --out "$work/dark" --shots 1 --samples 1 2> "$work/dark.err"; rc=$?; set -e
[ $rc = 2 ] || fail "no lights: exit $rc, expected 2: $(cat "$work/dark.err")"
grep -q "$work/dark.yaml: field 'lights'" "$work/dark.err" || fail "no lights: message: $(cat "$work/dark.err")"
[ ! -e "$work/dark" ] || fail "no lights: $work/dark was created"

# 2. A priori forward kinematics fails at a planned pose.
start=$(date +%s)
set +e; "$sgcal" run --scene "$scene" --perturbation-mm 20 --out "$work/fk" --shots 1 --samples 1 2> "$work/fk.err"; rc=$?; set -e
[ $rc = 1 ] || fail "a priori FK: exit $rc, expected 1: $(cat "$work/fk.err")"
grep -q "before rendering: the a priori model has no forward kinematics solution at planned pose" "$work/fk.err" ||
  fail "a priori FK: message: $(cat "$work/fk.err")"
[ ! -e "$work/fk" ] || fail "a priori FK: $work/fk was created"
[ $(( $(date +%s) - start )) -lt 30 ] || fail "a priori FK: took $(( $(date +%s) - start )) s, expected seconds"

# 3. Fails after rendering: keeps what it made.
awk '/^poses:/{print "poses:\n  plan: explicit\n  list:\n    - {position_m: [0, 0, 0.30], rpy_deg: [0, 0, 0]}"; skip=1; next}
     skip && /^[a-z]/{skip=0} !skip' "$scene" > "$work/one-pose.yaml"
for attempt in 1 2; do
  set +e
  "$sgcal" run --scene "$work/one-pose.yaml" --methods paper --shading flat --shots 1 --out "$work/kept" 2> "$work/kept.err"
  rc=$?; set -e
  [ $rc = 1 ] || fail "after rendering (attempt $attempt): exit $rc, expected 1: $(cat "$work/kept.err")"
  grep -q "is kept in $work/kept" "$work/kept.err" || fail "after rendering: message: $(cat "$work/kept.err")"
  for f in failure.txt a_priori.yaml dataset/manifest.json .sgcal-output; do
    [ -f "$work/kept/$f" ] || fail "after rendering: $work/kept/$f missing"
  done
  grep -q "^sgcal run failed: $work/kept/observations.json: " "$work/kept/failure.txt" || fail "failure.txt lacks the error: $(cat "$work/kept/failure.txt")"
  grep -q "run: 3 frames" "$work/kept/failure.txt" || fail "failure.txt lacks the log: $(cat "$work/kept/failure.txt")"
  [ -z "$(find "$work" -maxdepth 1 -name '.*staging*')" ] || fail "staging left behind"
done
echo "ok: no light refused (exit 2), a priori FK refused before rendering (exit 1), a failed run's output kept"
