#!/usr/bin/env bash
# dataset_annotations_test.sh SGCAL WORKDIR
# Renders small datasets of different kinds and checks their annotations
# against the images with tests/dataset_annotations_check.py (an independent
# reader): RLE masks, outlines on the mask boundaries, keypoints, checksums.
#  1. the default spec at 320x240 (random platforms, distortion, distractors, occluders), seed 11;
#  2. the same with 8 distractors each frame (boxes among them) and every frame occluded, seed 5;
#  3. the built-in scene's own platform and cameras at full size (platform.source: scene), seed 2.
set -u
sgcal=$1; work=$2
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
rm -rf "$work"; mkdir -p "$work"
printf 'cameras: {width: 320, height: 240}\nrender: {samples_per_pixel: 4}\n' > "$work/small.yaml"
printf 'cameras: {width: 320, height: 240}\nrender: {samples_per_pixel: 4}\ndistractors: {count: [8, 8], occluder_probability: 1, box_probability: 0.6}\n' > "$work/cluttered.yaml"
printf 'platform: {source: scene}\nrender: {samples_per_pixel: 4}\n' > "$work/scene.yaml"
status=0
for c in "small 11 12" "cluttered 5 12" "scene 2 6"; do
  set -- $c
  "$sgcal" -q dataset --count "$3" --seed "$2" --randomize "$work/$1.yaml" --out "$work/$1" >/dev/null || { echo "FAIL: $1: sgcal dataset failed"; exit 1; }
  echo "== $1 (seed $2, $3 frames)"
  /usr/bin/python3 "$here/dataset_annotations_check.py" "$work/$1" || status=1
done
exit $status
