#!/usr/bin/env bash
# run_determinism.sh SGCAL SCENE WORKDIR
# `sgcal run` twice, on 1 and on 2 threads: every file it writes for machines
# (report, observations, calibrations, a priori scene, manifest, truth, images)
# must be the same bytes (conventions.md, "Determinism"); the observations are
# those `sgcal detect` writes for the same dataset.
set -eu
sgcal=$1; scene=$2; work=$3
rm -rf "$work"; mkdir -p "$work"
"$sgcal" -q run --scene "$scene" --shots 1 --samples 4 --threads 1 --out "$work/t1" >/dev/null
"$sgcal" -q run --scene "$scene" --shots 1 --samples 4 --threads 2 --out "$work/t2" >/dev/null
cd "$work/t1"
n=0
while IFS= read -r f; do
  cmp -s "$f" "../t2/$f" || { echo "differs between 1 and 2 threads: $f"; exit 1; }
  n=$((n + 1))
done < <(find . -type f ! -name '*.png' -o -type f -path './dataset/images/*' | sort)
echo "$n files identical"
# The run detects each frame while the next ones render (pipeline/background_detection.h): its
# observations are the bytes `sgcal detect` writes for the finished dataset.
"$sgcal" -q detect --dataset dataset --scene a_priori.yaml --threads 2 --out detected_after.json
cmp -s observations.json detected_after.json || { echo "the run's observations differ from sgcal detect's"; exit 1; }
echo "observations identical to sgcal detect's"
