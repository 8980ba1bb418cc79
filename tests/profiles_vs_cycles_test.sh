#!/usr/bin/env bash
# profiles_vs_cycles_test.sh SGCAL WORKDIR
# sgcal's photoreal shading against Blender Cycles on frames it did not render:
# tests/data/cycles-small holds 6 frames of a 320x240 deltalab (the small-run
# scene, 2 poses) rendered by scripts/blender/render_dataset.py (Cycles 3.4.1,
# 64 samples, 1 DN, --exposure sensor), with their manifest, scene and truth.
# sgcal renders the same frames with and without --reflections, and
# scripts/blender/compare_profiles.py compares the intensity across every fully
# visible outline with Cycles'. With reflections the profiles must be closer to
# Cycles' than without, by both measures: the shape (each profile over its own
# contrast; measured 0.098 against 0.132, median over 55 outlines) by at least
# 15 %, and the mean |difference| over the Cycles contrast (0.192 against 0.219).
# No Blender needed: the Cycles frames are committed.
set -eu
sgcal=$1; work=$2
here=$(cd "$(dirname "$0")/.." && pwd)
data="$here/tests/data/cycles-small"
rm -rf "$work"; mkdir -p "$work"
"$sgcal" -q render --scene "$data/scene.yaml" --out "$work/former" >/dev/null
"$sgcal" -q render --reflections --scene "$data/scene.yaml" --out "$work/reflections" >/dev/null
for v in former reflections; do
  /usr/bin/python3 "$here/scripts/blender/compare_profiles.py" "$work/$v" "$data" --json "$work/$v.json"
done
/usr/bin/python3 - "$work/former.json" "$work/reflections.json" <<'PY'
import json, sys
f, r = (json.load(open(p)) for p in sys.argv[1:3])
print("former: median %.3f, shape %.3f; reflections: median %.3f, shape %.3f (%d outlines)"
      % (f["median"], f["shape_median"], r["median"], r["shape_median"], r["outlines"]))
assert r["outlines"] >= 40, "expected at least 40 outlines compared, got %d" % r["outlines"]
assert r["shape_median"] < 0.85 * f["shape_median"], "shape: expected reflections below 0.85 x the former's"
assert r["median"] < f["median"], "mean |difference|: expected reflections below the former's"
PY
