#!/usr/bin/env bash
# submit.sh COUNT OUT SHARDS [SEED] [SPEC]
#
# Renders an `sgcal dataset` of COUNT frames on a SLURM cluster: one array job
# of SHARDS tasks (scripts/slurm/dataset.sbatch, task I writes OUT/shard-I),
# then a merge job (scripts/slurm/merge.sbatch, --dependency=afterok on the
# whole array) that writes OUT/dataset, byte-identical to a single run of all
# COUNT frames, and verifies it. Both jobs are queued now; this returns at once.
#
#   scripts/slurm/submit.sh 10000 /scratch/ds 16 1 configs/spec.yaml
#
# Arguments:
#   COUNT   frames in the whole dataset
#   OUT     output parent folder (shared by all nodes); created if missing
#   SHARDS  K, array tasks (1..COUNT)
#   SEED    seed of every draw (default: the scene's)
#   SPEC    randomisation spec YAML passed as --randomize (default: none)
# Environment:
#   SGCAL          the sgcal binary (default: sgcal on PATH), made absolute
#   CPUS_PER_TASK  CPUs per shard task (default: dataset.sbatch's, 2);
#                  WORKERS defaults to it inside the task
#   WORKERS        rendering threads per task (default: the task's CPUs)
#   sbatch's own input variables apply to both jobs, e.g. SBATCH_PARTITION,
#   SBATCH_ACCOUNT, SBATCH_TIMELIMIT, SBATCH_QOS.
#
# Prints the two job ids on stdout, one per line: "array_job=ID" then
# "merge_job=ID". Logs: OUT/logs/shard-I.out and OUT/logs/merge.out (appended
# to on requeue). If a shard fails the merge job is cancelled
# (--kill-on-invalid-dep); running the same submit.sh again then resumes every
# unfinished shard (finished ones say "already complete") and merges.
# Exit codes: 0 submitted, 2 bad input, 1 sbatch failed.
set -euo pipefail

die() { printf 'submit.sh: error: %s\n' "$*" >&2; exit 2; }
is_pos() { [[ $1 =~ ^[0-9]+$ ]] && (( 10#$1 > 0 )); }
usage="usage: submit.sh COUNT OUT SHARDS [SEED] [SPEC]"
(( $# >= 3 && $# <= 5 )) || die "$usage"
count=$1; out=$2; shards=$3; seed=${4-}; spec=${5-}
here=$(cd -- "$(dirname -- "${BASH_SOURCE[0]}")" && pwd -P)

is_pos "$count" || die "COUNT: expected a positive integer, got '$count'"
is_pos "$shards" || die "SHARDS: expected a positive integer, got '$shards'"
count=$((10#$count)); shards=$((10#$shards))
(( shards <= count )) || die "$shards shards for $count frames: at most COUNT shards"
[[ -z $seed || $seed =~ ^[0-9]+$ ]] || die "SEED: expected a non-negative integer, got '$seed'"
[[ -n $out ]] || die "OUT: required"
# sbatch turns a backslash in --output into "no %-patterns", so every task would share one log.
[[ $out != *\\* && $out != *$'\n'* ]] || die "OUT: a backslash or newline in the path is not supported by sbatch --output"
if [[ -n $spec ]]; then
  [[ -f $spec ]] || die "SPEC: no such file '$spec'"
  spec=$(cd -- "$(dirname -- "$spec")" && pwd -P)/$(basename -- "$spec")
fi
sgcal=${SGCAL:-sgcal}
if [[ $sgcal != */* ]]; then
  resolved=$(command -v -- "$sgcal" 2>/dev/null) || die "SGCAL: no '$sgcal' on PATH (set SGCAL to the sgcal binary)"
  sgcal=$resolved
fi
[[ -x $sgcal && ! -d $sgcal ]] || die "SGCAL: '$sgcal' is not an executable"
sgcal=$(cd -- "$(dirname -- "$sgcal")" && pwd -P)/$(basename -- "$sgcal")
cpus=${CPUS_PER_TASK:-}
[[ -z $cpus ]] || is_pos "$cpus" || die "CPUS_PER_TASK: expected a positive integer, got '$cpus'"
command -v sbatch >/dev/null 2>&1 || { printf 'submit.sh: error: no sbatch on PATH\n' >&2; exit 1; }

mkdir -p -- "$out/logs"
out=$(cd -- "$out" && pwd -P)
logs=${out//%/%%}/logs   # sbatch --output expands %-patterns; %% is a literal %

# The jobs read their parameters from the environment (sbatch --export=ALL, the
# default): values never travel through an sbatch option string.
export SGCAL=$sgcal COUNT=$count OUT=$out SHARDS=$shards SEED=$seed SPEC=$spec

array_args=(--parsable --array="0-$((shards - 1))" --chdir="$out" --output="$logs/shard-%a.out")
[[ -z $cpus ]] || array_args+=(--cpus-per-task="$cpus")
array_id=$(sbatch "${array_args[@]}" "$here/dataset.sbatch") || { printf 'submit.sh: error: sbatch of the array job failed\n' >&2; exit 1; }
array_id=${array_id%%;*}   # "id;cluster" on multi-cluster setups
[[ $array_id =~ ^[0-9]+$ ]] || { printf 'submit.sh: error: unexpected sbatch answer %q\n' "$array_id" >&2; exit 1; }

if ! merge_id=$(sbatch --parsable --dependency="afterok:$array_id" --kill-on-invalid-dep=yes \
    --chdir="$out" --output="$logs/merge.out" "$here/merge.sbatch"); then
  printf 'submit.sh: error: sbatch of the merge job failed; cancelling array job %s\n' "$array_id" >&2
  scancel "$array_id" 2>/dev/null || true
  exit 1
fi
merge_id=${merge_id%%;*}

printf 'submit.sh: array job %s (%d shards of %d frames into %s/shard-*), merge job %s (into %s/dataset); logs in %s/logs\n' \
  "$array_id" "$shards" "$count" "$out" "$merge_id" "$out" "$out" >&2
printf 'array_job=%s\nmerge_job=%s\n' "$array_id" "$merge_id"
