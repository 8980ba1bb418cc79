#!/usr/bin/env bash
# detect_inside_reach_test.sh SGCAL WORKDIR
# The model detector on frames sgcal did not render: tests/data/cycles-small
# (6 Blender Cycles frames, 320x240, 64 samples, 1 DN; see
# profiles_vs_cycles_test.sh), detected with the step fit's default reach into
# the leg (4 px) and with --inside-reach-px 2 and 3, each scored against the
# exact truth (--truth-report). Near a polished leg's silhouette Cycles' images
# darken over the last 2-3 px, which one linear ramp over 4 px cannot follow
# (docs/vision.md): with either shorter reach the outline offset RMS must be
# below 0.8x the default's (measured 0.159 and 0.209 against 0.274 px), its
# median lower (0.095 and 0.117 against 0.152 px) and no fewer legs found (14
# and 13 against 12 of 23).
set -eu
sgcal=$1; work=$2
here=$(cd "$(dirname "$0")/.." && pwd)
data="$here/tests/data/cycles-small"
rm -rf "$work"; mkdir -p "$work"
for r in 0 2 3; do
  "$sgcal" -q detect --dataset "$data" --inside-reach-px "$r" --out "$work/obs_$r.json" \
    --truth-report "$work/truth_$r.json" >/dev/null
done
/usr/bin/python3 - "$work"/truth_{0,2,3}.json <<'PY'
import json, sys
d, *shorter = (json.load(open(p))["detection_truth"] for p in sys.argv[1:4])
show = lambda t: "%d/%d legs, offset RMS %.4f px, median %.4f, bias %+.4f" % (
    t["strong_found"], t["strong"], t["offset_rms_px"], t["offset_median_px"], t["offset_mean_outward_px"])
print("reach 4 px: " + show(d))
assert d["strong"] >= 20, "expected at least 20 legs of contrast >= 5x noise, got %d" % d["strong"]
for r, s in zip((2, 3), shorter):
    print("reach %d px: %s" % (r, show(s)))
    assert s["offset_rms_px"] < 0.8 * d["offset_rms_px"], "offset RMS: expected reach %d below 0.8x the default's" % r
    assert s["offset_median_px"] < d["offset_median_px"], "offset median: expected reach %d below the default's" % r
    assert s["strong_found"] >= d["strong_found"], "legs found: expected reach %d no fewer than the default" % r
PY
