#!/usr/bin/env bash
# merge.sbatch: merge the K shards written by dataset.sbatch into one dataset,
# then verify it.
#
# Usually submitted by scripts/slurm/submit.sh with
# --dependency=afterok:<array job id>, so it starts once every shard finished.
# By hand:
#
#   OUT=/scratch/ds SHARDS=8 SGCAL=/opt/sgcal/bin/sgcal \
#     sbatch --dependency=afterok:1234 --output=/scratch/ds/logs/merge.out scripts/slurm/merge.sbatch
#
# Environment:
#   OUT      parent folder of $OUT/shard-0 .. $OUT/shard-(K-1)   required
#   SHARDS   K, the number of shards                             required
#   SGCAL    the sgcal binary                                    default: sgcal on PATH
#
# Writes $OUT/dataset: byte-identical to one run of all COUNT frames
# (`sgcal dataset merge`), then runs `sgcal dataset verify` on it (every
# SHA-256 of the manifest). Rerunning it (requeue, resubmission) is safe: a
# finished merge copies nothing and verifies again.
#
# Nothing read from the environment is ever evaluated. Exit codes: 0 merged and
# verified, 2 bad input, otherwise sgcal's (1 failure).
#
#SBATCH --job-name=sgcal-merge
#SBATCH --cpus-per-task=1
#SBATCH --requeue
#SBATCH --open-mode=append
set -euo pipefail

die() { printf 'merge.sbatch: error: %s\n' "$*" >&2; exit 2; }
is_pos() { [[ $1 =~ ^[0-9]+$ ]] && (( 10#$1 > 0 )); }
as_arg_path() { if [[ $1 == -* ]]; then printf './%s' "$1"; else printf '%s' "$1"; fi; }

sgcal=${SGCAL:-sgcal}
out=${OUT:-}
shards=${SHARDS:-}

command -v -- "$sgcal" >/dev/null 2>&1 || die "SGCAL: no executable '$sgcal' (set SGCAL to the sgcal binary)"
[[ -n $out ]] || die "OUT: required (the parent folder of the shards)"
is_pos "$shards" || die "SHARDS: expected a positive integer, got '$shards'"
shards=$((10#$shards))

inputs=()
for ((i = 0; i < shards; ++i)); do
  [[ -d $out/shard-$i ]] || die "no shard folder '$out/shard-$i' (did array task $i run?)"
  inputs+=("$(as_arg_path "$out/shard-$i")")
done
merged=$(as_arg_path "$out/dataset")

printf 'merge.sbatch: %d shards into %s (job %s, restart %s)\n' "$shards" "$out/dataset" "${SLURM_JOB_ID:-none}" "${SLURM_RESTART_COUNT:-0}"
"$sgcal" dataset merge --out "$merged" "${inputs[@]}"
"$sgcal" dataset verify "$merged"
