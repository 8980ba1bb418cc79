#!/usr/bin/env bash
# detect_inside_reach_test.sh SGCAL WORKDIR
# The model detector on frames sgcal did not render: tests/data/cycles-small
# (6 Blender Cycles frames, 320x240, 64 samples, 1 DN; see
# profiles_vs_cycles_test.sh), detected with the step fit's default reach into
# the leg (4 px) and with --inside-reach-px 2, each scored against the exact
# truth (--truth-report). Near a polished leg's silhouette Cycles' images
# darken over the last 2-3 px, which one linear ramp over 4 px cannot follow
# (docs/vision.md): with the shorter reach the outline offset RMS must be below
# 0.8x the default's (measured 0.159 against 0.274 px), its median lower
# (0.095 against 0.152 px) and no fewer legs found (14 against 12 of 23).
set -eu
sgcal=$1; work=$2
here=$(cd "$(dirname "$0")/.." && pwd)
data="$here/tests/data/cycles-small"
rm -rf "$work"; mkdir -p "$work"
for r in 0 2; do
  "$sgcal" -q detect --dataset "$data" --inside-reach-px "$r" --out "$work/obs_$r.json" \
    --truth-report "$work/truth_$r.json" >/dev/null
done
/usr/bin/python3 - "$work/truth_0.json" "$work/truth_2.json" <<'PY'
import json, sys
d, s = (json.load(open(p))["detection_truth"] for p in sys.argv[1:3])
print("reach 4 px: %d/%d legs, offset RMS %.4f px, median %.4f, bias %+.4f; reach 2 px: %d/%d, %.4f, %.4f, %+.4f"
      % (d["strong_found"], d["strong"], d["offset_rms_px"], d["offset_median_px"], d["offset_mean_outward_px"],
         s["strong_found"], s["strong"], s["offset_rms_px"], s["offset_median_px"], s["offset_mean_outward_px"]))
assert d["strong"] >= 20, "expected at least 20 legs of contrast >= 5x noise, got %d" % d["strong"]
assert s["offset_rms_px"] < 0.8 * d["offset_rms_px"], "offset RMS: expected reach 2 below 0.8x the default's"
assert s["offset_median_px"] < d["offset_median_px"], "offset median: expected reach 2 below the default's"
assert s["strong_found"] >= d["strong_found"], "legs found: expected reach 2 no fewer than the default"
PY
