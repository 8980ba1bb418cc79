#!/usr/bin/env bash
# detect_pair_width_test.sh SGCAL WORKDIR
# The width check's retry from paired edge points (--pair-width-px,
# DetectorOptions::pair_width_px) on frames sgcal did not render:
# tests/data/cycles-small (6 Blender Cycles frames, 320x240, 64 samples, 1 DN),
# detected without and with --pair-width-px 0.5 and scored against the exact
# truth (--truth-report). On these polished legs one line of a first pair
# often runs onto a mirrored edge inside the leg and the leg is given up as
# inconsistent_width; the retry must find more legs (measured 14 against 12
# of 23), every leg found without it still found and measured exactly as
# before (the retry runs only after a failed width check), none reported ok where
# the truth marks it hidden, and the outline offset RMS over all legs found
# within 1.1x of the RMS without it (measured 0.2765 against 0.2735 px: the
# added legs are about as accurate as the others).
set -eu
sgcal=$1; work=$2
here=$(cd "$(dirname "$0")/.." && pwd)
data="$here/tests/data/cycles-small"
rm -rf "$work"; mkdir -p "$work"
for p in 0 0.5; do
  "$sgcal" -q detect --dataset "$data" --pair-width-px "$p" --out "$work/obs_$p.json" \
    --truth-report "$work/truth_$p.json" >/dev/null
done
/usr/bin/python3 - "$work" <<'PY'
import json, sys
w = sys.argv[1]
t0, t1 = (json.load(open("%s/truth_%s.json" % (w, p)))["detection_truth"] for p in ("0", "0.5"))
def ok_legs(p):
    return {(f["id"], l["index"]): l for f in json.load(open("%s/obs_%s.json" % (w, p)))["frames"]
            for l in f["legs"] if l["status"] == "ok"}
show = lambda t: "%d/%d legs, offset RMS %.4f px, median %.4f, bias %+.4f" % (
    t["strong_found"], t["strong"], t["offset_rms_px"], t["offset_median_px"], t["offset_mean_outward_px"])
print("without pairs: " + show(t0))
print("with pairs (0.5 px): " + show(t1))
assert t0["strong"] >= 20, "expected at least 20 legs of contrast >= 5x noise, got %d" % t0["strong"]
assert t1["strong_found"] > t0["strong_found"], "legs found: expected more with pairs, got %d vs %d" % (t1["strong_found"], t0["strong_found"])
ok0, ok1 = ok_legs("0"), ok_legs("0.5")
lost = set(ok0) - set(ok1)
assert not lost, "legs found without pairs lost with them: %s" % sorted(lost)
# The retry runs only for a leg that failed the width check: every leg found without it is measured as before.
changed = sorted(k for k in ok0 if ok0[k] != ok1[k])
assert not changed, "legs found without pairs measured differently with them: %s" % changed
assert t1["ok_on_occluded"] == 0, "expected no leg ok where the truth marks it hidden, got %d" % t1["ok_on_occluded"]
assert t1["offset_rms_px"] <= 1.1 * t0["offset_rms_px"], "offset RMS: expected within 1.1x of %.4f, got %.4f" % (t0["offset_rms_px"], t1["offset_rms_px"])
PY
