#!/usr/bin/env bash
# dataset_memory.sh SGCAL WORKDIR [FRAMES...]
# Peak resident memory (GNU time's %M) of `sgcal dataset` for growing frame
# counts on a small fast spec (160x120, flat, 2 samples): it must not grow
# with the count (one frame per worker in memory, index files streamed).
set -eu
sgcal=$1; work=$2; shift 2
counts=${*:-100 1000}
rm -rf "$work"; mkdir -p "$work"
printf 'cameras: {width: 160, height: 120}\nrender: {samples_per_pixel: 2, shading: flat}\n' > "$work/spec.yaml"
printf '%8s %14s %10s %12s\n' frames peak_rss_MiB wall_s frames_per_s
for n in $counts; do
  /usr/bin/time -f '%M %e' -o "$work/time-$n" "$sgcal" -q dataset --count "$n" --seed 3 --randomize "$work/spec.yaml" \
    --out "$work/ds-$n" >/dev/null
  read -r kb s < "$work/time-$n"
  awk -v n="$n" -v kb="$kb" -v s="$s" 'BEGIN { printf "%8d %14.1f %10.2f %12.1f\n", n, kb / 1024, s, n / s }'
  rm -rf "$work/ds-$n"
done
