#!/usr/bin/env bash
# detect_reach_error_test.sh SGCAL WORKDIR
# Issue 15's uncertainty target on frames sgcal did not render: the reported
# outline sigma (sigma_offset_px) within 1.5x of the actual offset RMS. On
# tests/data/cycles-small (6 Blender Cycles frames, 320x240, 64 samples, 1 DN;
# see profiles_vs_cycles_test.sh) the model detector runs with its default
# --reach-error-scale (1) and with 0 (the edge scatter and the step model's
# misfit alone), each scored against the exact truth (--truth-report: the RMS
# of the sigmas of the lines sampled against the RMS of their offsets).
# Measured: 0.86 with the reach error, 0.55 without. The lines themselves must
# be the same both ways (the option changes only the sigmas).
set -eu
sgcal=$1; work=$2
here=$(cd "$(dirname "$0")/.." && pwd)
data="$here/tests/data/cycles-small"
rm -rf "$work"; mkdir -p "$work"
for s in 0 1; do
  "$sgcal" -q detect --dataset "$data" --reach-error-scale "$s" --out "$work/obs_$s.json" \
    --truth-report "$work/truth_$s.json" >/dev/null
done
/usr/bin/python3 - "$work" <<'PY'
import json, sys
w = sys.argv[1]
t = {s: json.load(open("%s/truth_%s.json" % (w, s)))["detection_truth"] for s in ("0", "1")}
ratio = {s: t[s]["sigma_offset_rms_px"] / t[s]["offset_rms_px"] for s in t}
for s in ("0", "1"):
    print("--reach-error-scale %s: %d/%d legs, offset RMS %.4f px, sigma_offset RMS %.4f px: ratio %.2f" % (
        s, t[s]["strong_found"], t[s]["strong"], t[s]["offset_rms_px"], t[s]["sigma_offset_rms_px"], ratio[s]))
assert t["0"]["strong"] >= 20, "expected at least 20 legs of contrast >= 5x noise, got %d" % t["0"]["strong"]
assert t["0"]["offset_rms_px"] == t["1"]["offset_rms_px"], "the lines changed with --reach-error-scale"
assert 1 / 1.5 <= ratio["1"] <= 1.5, "sigma_offset RMS / offset RMS: expected in [0.67, 1.5], got %.2f" % ratio["1"]
assert ratio["0"] < ratio["1"], "expected the reach error to raise the sigmas"
PY
