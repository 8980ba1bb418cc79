#!/usr/bin/env bash
# simulate_roundtrip.sh SGCAL WORKDIR
# `sgcal simulate --save-observations` writes each trial's injected
# observations and its a priori scene; `sgcal calibrate` on them must give the
# trial's parameters back (same code, same inputs: equal to 1e-12 m), and the
# simulation.json must follow conventions.md.
set -eu
sgcal=$1; work=$2
rm -rf "$work"; mkdir -p "$work"
"$sgcal" -q simulate --trials 3 --seed 7 --methods paper,ml --out "$work/sim" --save-observations "$work/obs" >"$work/stdout.txt"
grep -q "reproduces the paper" "$work/stdout.txt"
t="$work/obs/deg/trial_001"
for f in observations.json a_priori.yaml truth.yaml ground_truth.json calibration.json calibration_paper.json calibration_ml.json; do
  [ -s "$t/$f" ] || { echo "missing $t/$f"; exit 1; }
done
"$sgcal" -q calibrate --observations "$t/observations.json" --scene "$t/a_priori.yaml" --out "$work/again.json" >/dev/null
"$sgcal" -q calibrate --method ml --observations "$t/observations.json" --scene "$t/a_priori.yaml" --out "$work/again_ml.json" >/dev/null
# Every result carries a verdict (calib/solution_check.h); ml's own is plausible.
grep -q '"verdict": "plausible"' "$work/again_ml.json"
grep -q '"verdict": "\(plausible\|inconsistent\)"' "$work/again.json"
# An a priori whose q0_1 is 40 mm off (the stroke is 100 mm): the data put q0_1 back at the truth, farther from the
# a priori than a quarter of the stroke, so the result is implausible: exit 1, the result kept for inspection.
/usr/bin/python3 - "$t/a_priori.yaml" "$work/a_priori_off.yaml" <<'PY'
import re, sys
s = open(sys.argv[1]).read()
s, n = re.subn(r"(encoder_offsets_m: \[)([-0-9.e]+)", lambda m: m.group(1) + repr(float(m.group(2)) + 0.04), s)
assert n == 1
open(sys.argv[2], "w").write(s)
PY
set +e
"$sgcal" -q calibrate --method ml --observations "$t/observations.json" --scene "$work/a_priori_off.yaml" \
  --out "$work/off.json" >"$work/off_stdout.txt" 2>"$work/off_stderr.txt"
rc=$?
set -e
[ "$rc" = 1 ] || { echo "implausible result: expected exit 1, got $rc"; cat "$work/off_stderr.txt"; exit 1; }
grep -q "is implausible (written to $work/off.json" "$work/off_stderr.txt"
grep -q "^verdict: implausible: q0_1 = " "$work/off_stdout.txt"
grep -q '"verdict": "implausible"' "$work/off.json"
# sgcal compare: the same result against the trial's truth.
"$sgcal" compare --result "$t/calibration.json" --truth "$t/truth.yaml" --a-priori "$t/a_priori.yaml" \
  --out "$work/comparison.json" >"$work/compare.txt"
grep -q "dX (eq. 13, 10 random poses)" "$work/compare.txt"
grep -q '"format": "sgcal-comparison"' "$work/comparison.json"
/usr/bin/python3 - "$t/calibration.json" "$work/again.json" "$work/sim/simulation.json" "$t/calibration_ml.json" "$work/again_ml.json" <<'PY'
import json, sys
a = json.load(open(sys.argv[1]))["parameters"]
b = json.load(open(sys.argv[2]))["parameters"]
assert len(a) == 30 and set(a) == set(b), "30 parameters expected"
worst = max(abs(a[k] - b[k]) for k in a)
assert worst <= 1e-12, "re-identification differs by %g m" % worst
am = json.load(open(sys.argv[4]))["parameters"]
bm = json.load(open(sys.argv[5]))["parameters"]
worst_ml = max(abs(am[k] - bm[k]) for k in am)
assert worst_ml <= 1e-12, "ml re-identification differs by %g m" % worst_ml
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
    # Several methods: R's own fields are the first's, every method's under "methods"; ml predicts its
    # uncertainty, so it has predicted, observed and Cramer-Rao standard deviations and the efficiency.
    assert set(R["methods"]) == {"paper", "ml"}, R.keys()
    assert R["parameters"] == R["methods"]["paper"]["parameters"]
    for k, v in R["methods"]["ml"]["parameters"].items():
        for f in ("predicted_std_m", "observed_std_m", "crlb_std_m", "efficiency"):
            assert f in v and v[f] >= 0, (r, k, f)
        assert v["crlb_std_m"] > 0 and v["predicted_std_m"] > 0, (r, k)
    for m in ("paper", "ml"):
        trials = R["methods"][m]["per_trial"]
        assert [t["trial"] for t in trials] == [0, 1, 2], trials
        for t in trials:
            if t["ok"]:
                assert set(t["error_m"]) == set(a), (m, t)
print("ml re-identified to %g m" % worst_ml)
print("re-identified to %g m; simulation.json follows conventions.md" % worst)
PY
