#!/usr/bin/env bash
# dataset.sbatch: render one shard of an `sgcal dataset` per SLURM array task.
#
# Usually submitted by scripts/slurm/submit.sh (which also queues the merge).
# By hand, for K shards:
#
#   COUNT=10000 OUT=/scratch/ds SEED=1 SPEC=/path/spec.yaml SGCAL=/opt/sgcal/bin/sgcal \
#     sbatch --array=0-7 --output=/scratch/ds/logs/shard-%a.out scripts/slurm/dataset.sbatch
#
# Array task I renders shard I of K into $OUT/shard-I, i.e. frames
# [I*COUNT/K, (I+1)*COUNT/K); the shard index is $SLURM_ARRAY_TASK_ID itself,
# so the array must be 0-(K-1) (a throttle such as --array=0-7%4 is fine).
#
# Environment (sbatch passes the submitting shell's environment, --export=ALL):
#   COUNT    frames in the whole dataset (all shards)            required
#   OUT      parent folder; this task writes $OUT/shard-I        required
#   SGCAL    the sgcal binary                                    default: sgcal on PATH
#   SEED     seed of every draw                                  default: the scene's
#   SPEC     randomisation spec (YAML), `--randomize`            default: none (built-in defaults)
#   SHARDS   K; set it when resubmitting only some tasks         default: $SLURM_ARRAY_TASK_COUNT
#            (e.g. `--array=3` alone has SLURM_ARRAY_TASK_COUNT=1)
#   WORKERS  rendering threads (1-64)                            default: $SLURM_CPUS_PER_TASK, else 2
#
# Resumable: a requeued, preempted, timed-out or resubmitted task runs the very
# same command on the same $OUT/shard-I; sgcal resumes an unfinished shard and
# answers "already complete" (exit 0) for a finished one. Logs are opened in
# append mode so a requeued task keeps its earlier output.
#
# Nothing read from the environment is ever evaluated: every value is checked
# and passed to sgcal as one quoted argument. Exit codes: 0 ok, 2 bad input,
# otherwise sgcal's (1 failure).
#
#SBATCH --job-name=sgcal-dataset
#SBATCH --cpus-per-task=2
#SBATCH --requeue
#SBATCH --open-mode=append
set -euo pipefail

die() { printf 'dataset.sbatch: error: %s\n' "$*" >&2; exit 2; }
# A non-negative decimal integer (checked before any arithmetic: bash
# arithmetic would otherwise evaluate the text as an expression).
is_uint() { [[ $1 =~ ^[0-9]+$ ]]; }
is_pos() { is_uint "$1" && (( 10#$1 > 0 )); }
in_1_64() { is_uint "$1" && (( 10#$1 >= 1 && 10#$1 <= 64 )); }
# A path sgcal cannot mistake for an option.
as_arg_path() { if [[ $1 == -* ]]; then printf './%s' "$1"; else printf '%s' "$1"; fi; }

sgcal=${SGCAL:-sgcal}
count=${COUNT:-}
out=${OUT:-}
seed=${SEED:-}
spec=${SPEC:-}
task=${SLURM_ARRAY_TASK_ID:-}
shards=${SHARDS:-${SLURM_ARRAY_TASK_COUNT:-}}
workers=${WORKERS:-${SLURM_CPUS_PER_TASK:-2}}

command -v -- "$sgcal" >/dev/null 2>&1 || die "SGCAL: no executable '$sgcal' (set SGCAL to the sgcal binary)"
is_pos "$count" || die "COUNT: expected a positive integer, got '$count'"
[[ -n $out ]] || die "OUT: required (the parent folder of the shards)"
is_uint "$task" || die "SLURM_ARRAY_TASK_ID: expected an integer, got '$task' (submit with --array=0-(K-1))"
is_pos "$shards" || die "SHARDS / SLURM_ARRAY_TASK_COUNT: expected a positive integer, got '$shards'"
[[ -z $seed ]] || is_uint "$seed" || die "SEED: expected a non-negative integer, got '$seed'"
[[ -z $spec || -f $spec ]] || die "SPEC: no such file '$spec'"
if [[ -z ${WORKERS:-} ]] && is_uint "$workers" && (( 10#$workers > 64 )); then workers=64; fi
in_1_64 "$workers" || die "WORKERS: expected 1-64, got '$workers'"

# Decimal, as sgcal reads a leading 0 as octal: 011 is 11 here, not 9.
[[ -z $seed ]] || { seed=${seed#"${seed%%[!0]*}"}; seed=${seed:-0}; }
count=$((10#$count)); task=$((10#$task)); shards=$((10#$shards)); workers=$((10#$workers))
(( task < shards )) || die "shard $task is outside 0..$((shards - 1)): submit with --array=0-$((shards - 1)) (or set SHARDS)"
(( shards <= count )) || die "$shards shards for $count frames: at most COUNT shards"

mkdir -p -- "$out"
args=(dataset --count "$count" --out "$(as_arg_path "$out/shard-$task")" --shard "$task/$shards" --workers "$workers")
[[ -z $seed ]] || args+=(--seed "$seed")
[[ -z $spec ]] || args+=(--randomize "$(as_arg_path "$spec")")

printf 'dataset.sbatch: shard %d/%d on %s (job %s, restart %s):' "$task" "$shards" "$(hostname -s 2>/dev/null || echo '?')" \
  "${SLURM_ARRAY_JOB_ID:-none}_${task}" "${SLURM_RESTART_COUNT:-0}"
printf ' %q' "$sgcal" "${args[@]}"
printf '\n'
exec "$sgcal" "${args[@]}"
