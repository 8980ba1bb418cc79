#!/usr/bin/env bash
# simulate_roundtrip.sh SGCAL WORKDIR
# `sgcal simulate --save-observations` writes each trial's injected
# observations and its a priori scene; `sgcal calibrate` on them must give the
# trial's parameters back (same code, same inputs: equal to 1e-12 m), and the
# simulation.json must follow conventions.md.
set -eu
sgcal=$1; work=$2
rm -rf "$work"; mkdir -p "$work"
"$sgcal" -q simulate --trials 3 --seed 7 --out "$work/sim" --save-observations "$work/obs" >"$work/stdout.txt"
grep -q "reproduces the paper" "$work/stdout.txt"
t="$work/obs/deg/trial_001"
for f in observations.json a_priori.yaml truth.yaml ground_truth.json calibration.json; do
  [ -s "$t/$f" ] || { echo "missing $t/$f"; exit 1; }
done
"$sgcal" -q calibrate --observations "$t/observations.json" --scene "$t/a_priori.yaml" --out "$work/again.json" >/dev/null
# sgcal compare: the same result against the trial's truth.
"$sgcal" compare --result "$t/calibration.json" --truth "$t/truth.yaml" --a-priori "$t/a_priori.yaml" \
  --out "$work/comparison.json" >"$work/compare.txt"
grep -q "dX (eq. 13, 10 random poses)" "$work/compare.txt"
grep -q '"format": "sgcal-comparison"' "$work/comparison.json"
/usr/bin/python3 - "$t/calibration.json" "$work/again.json" "$work/sim/simulation.json" <<'PY'
import json, sys
a = json.load(open(sys.argv[1]))["parameters"]
b = json.load(open(sys.argv[2]))["parameters"]
assert len(a) == 30 and set(a) == set(b), "30 parameters expected"
worst = max(abs(a[k] - b[k]) for k in a)
assert worst <= 1e-12, "re-identification differs by %g m" % worst
s = json.load(open(sys.argv[3]))
assert s["format"] == "sgcal-simulation" and s["version"] == 1 and s["protocol"] == "paper"
assert s["trials"] == 3 and s["seed"] == 7
for r in ("deg", "rad"):
    R = s["readings"][r]
    assert set(R["parameters"]) == set(a)
    for k, v in R["parameters"].items():
        for f in ("mean_gain", "median_gain", "mean_abs_error_m"):
            assert f in v, (r, k, f)
    for f in ("position_error_before_m", "position_error_after_m", "orientation_error_before_rad", "orientation_error_after_rad"):
        assert f in R["accuracy"], (r, f)
print("re-identified to %g m; simulation.json follows conventions.md" % worst)
PY
