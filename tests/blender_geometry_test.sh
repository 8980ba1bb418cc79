#!/usr/bin/env bash
# blender_geometry_test.sh SGCAL FLAT_DATASET WORKDIR
# The second renderer (scripts/blender/render_dataset.py) draws sgcal's exact
# geometry: two frames of the flat CLI render re-rendered by Cycles as
# coverage images (--flat, 64 samples) put every fully visible silhouette on
# the truth's analytic lines (scripts/blender/check_geometry.py: mean within
# 0.01 px, RMS within 0.04 px; measured +0.0007 and 0.019 px: 64 samples per pixel leave that much sampling
# noise per profile); one photoreal Cycles frame is read by `sgcal detect`
# and scored against the truth. Exit 77 (skipped) without Blender, an
# optional dependency (deps/debian-optional-packages.txt).
set -eu
sgcal=$1; dataset=$2; work=$3
command -v blender >/dev/null 2>&1 || { echo "blender not installed: skipped"; exit 77; }
here=$(cd "$(dirname "$0")/.." && pwd)
rm -rf "$work"; mkdir -p "$work"
blender -b --factory-startup -P "$here/scripts/blender/render_dataset.py" -- --dataset "$dataset" \
  --out "$work/flat" --flat --samples 64 --frames 2 >"$work/flat.log" 2>&1 || { tail -20 "$work/flat.log"; exit 1; }
/usr/bin/python3 "$here/scripts/blender/check_geometry.py" "$work/flat" --max-mean-px 0.01 --max-rms-px 0.04
blender -b --factory-startup -P "$here/scripts/blender/render_dataset.py" -- --dataset "$dataset" \
  --out "$work/photoreal" --samples 16 --frames 1 >"$work/photoreal.log" 2>&1 || { tail -20 "$work/photoreal.log"; exit 1; }
"$sgcal" -q detect --dataset "$work/photoreal" --out "$work/obs.json" --truth-report "$work/truth.json"
grep -q '"format": "sgcal-detection-truth"' "$work/truth.json"
# Bad input: a refusal naming the field, nothing written.
if blender -b --factory-startup -P "$here/scripts/blender/render_dataset.py" -- --dataset "$dataset" \
  --out "$work/photoreal" --frames 1 >"$work/refused.log" 2>&1; then
  echo "expected a refusal of a non-empty --out"; exit 1
fi
grep -q "expected a new or empty folder" "$work/refused.log"
