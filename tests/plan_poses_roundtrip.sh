#!/usr/bin/env bash
# plan_poses_roundtrip.sh SGCAL WORKDIR
# `sgcal plan-poses` writes a scene whose explicit plan holds the T chosen
# poses; the same command gives the same bytes; `sgcal simulate` runs on it;
# its printed geometric mean is below the paper plan's.
set -eu
sgcal=$1; work=$2
rm -rf "$work"; mkdir -p "$work"
"$sgcal" -q plan-poses --count 8 --candidates 200 --out "$work/plan.yaml" >"$work/stdout.txt"
"$sgcal" -q plan-poses --count 8 --candidates 200 --out "$work/again.yaml" >/dev/null
cmp "$work/plan.yaml" "$work/again.yaml"
grep -q "plan: explicit" "$work/plan.yaml"
[ "$(grep -c '^  *- T:' "$work/plan.yaml")" = 8 ] || { grep -n "T:" "$work/plan.yaml" | head; echo "expected 8 poses"; exit 1; }
"$sgcal" -q simulate --scene "$work/plan.yaml" --trials 2 --methods ml --readings deg --out "$work/sim" >/dev/null
/usr/bin/python3 - "$work/stdout.txt" <<'PY'
import re, sys
t = open(sys.argv[1]).read()
m = re.search(r"geometric mean +([0-9.]+) um planned, +([0-9.]+) um for the paper's plan", t)
assert m, t
planned, paper = float(m.group(1)), float(m.group(2))
assert planned < paper, (planned, paper)
print("planned %.2f um < paper plan %.2f um" % (planned, paper))
PY
