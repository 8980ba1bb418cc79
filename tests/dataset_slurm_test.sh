#!/usr/bin/env bash
# dataset_slurm_test.sh SGCAL WORKDIR
#
# The SLURM path of `sgcal dataset` (scripts/slurm/), for real, on this machine.
#
# 1. A reference: one process renders all COUNT frames.
# 2. Always: the sbatch scripts' own commands run directly as plain bash, the
#    way SLURM would run them (SLURM_ARRAY_TASK_ID etc. set by hand): each of
#    the K shards with dataset.sbatch, then merge.sbatch. The merged folder must
#    be byte-identical to the reference (`diff -r`) and pass `sgcal dataset
#    verify`; a rerun task (what a requeue does) must answer "already complete";
#    hostile values (command substitutions, arithmetic injections) must be
#    refused or taken literally, never evaluated.
# 3. A private one-node SLURM cluster started by this script, all of its state
#    under WORKDIR and nothing global touched: munged with its own key, socket,
#    pid, log and seed files in WORKDIR; slurmctld and slurmd in the foreground
#    (their PIDs are the ones this script kills) with a slurm.conf written to
#    WORKDIR/slurm (proctrack/linuxproc, task/none, jobacct_gather/none: no
#    cgroups), SLURM_CONF pointing at it, free ports picked at random.
#    scripts/slurm/submit.sh queues the array job (K tasks) and the merge job
#    (afterok); once both finish, the merged dataset must again be
#    byte-identical to the reference and verify; then `scontrol requeue` of a
#    finished array task must rerun it into "already complete".
#
# Exit 0: all three passed. Exit 77 (CTest SKIP_RETURN_CODE): steps 1-2 passed
# but a SLURM daemon cannot run here; the reason (from its log) is printed.
# Exit 1: a failure. Everything started is stopped on exit (by PID).
# Takes about 30 s (2 cores).
set -u
(( $# == 2 )) || { echo "usage: dataset_slurm_test.sh SGCAL WORKDIR" >&2; exit 2; }
sgcal=$(cd -- "$(dirname -- "$1")" && pwd -P)/$(basename -- "$1")
[[ -x $sgcal ]] || { echo "FAIL: no executable $1"; exit 1; }
scripts=$(cd -- "$(dirname -- "${BASH_SOURCE[0]}")/../scripts/slurm" && pwd -P)
rm -rf -- "$2"; mkdir -p -- "$2"
work=$(cd -- "$2" && pwd -P)
cd -- "$work" || exit 1

count=8 shards=4 seed=7
spec=$work/spec.yaml
printf 'cameras: {width: 160, height: 120}\nrender: {samples_per_pixel: 2, shading: flat}\n' >"$spec"

fail() { echo "FAIL: $*"; exit 1; }
now() { date +%s.%N; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.1f", b - a }'; }
t_start=$(now)

# Daemons and jobs this script started; cleanup stops only these.
pids=() jobs=()
cleanup() {
  local rc=$? pid i
  trap - EXIT INT TERM
  if (( ${#jobs[@]} )); then
    scancel "${jobs[@]}" >/dev/null 2>&1
    for ((i = 0; i < 20; ++i)); do [[ -z $(squeue -h -o %i 2>/dev/null) ]] && break; sleep 0.5; done
  fi
  # Newest first: slurmd, slurmctld, then munged.
  for ((i = ${#pids[@]} - 1; i >= 0; --i)); do
    pid=${pids[i]}
    kill -TERM "$pid" 2>/dev/null || continue
    for _ in $(seq 40); do kill -0 "$pid" 2>/dev/null || break; sleep 0.25; done
    kill -KILL "$pid" 2>/dev/null
    wait "$pid" 2>/dev/null
  done
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# ---------------------------------------------------------------- 1. reference
t=$(now)
"$sgcal" -q dataset --count "$count" --out "$work/ref" --seed "$seed" --randomize "$spec" --workers 2 \
  >"$work/ref.log" 2>&1 || { cat "$work/ref.log"; fail "the single-process reference run"; }
echo "reference: $count frames in one process: $(since "$t") s"

# ----------------------------------------------------- 2. the scripts directly
t=$(now)
# A parent folder whose name would run a command if anything evaluated it.
# shellcheck disable=SC2016
direct=$work/'direct $(touch pwned) `touch pwned` q'
task_env=(env -u WORKERS -u SHARDS -u SLURM_CPUS_PER_TASK SGCAL="$sgcal" COUNT="$count" OUT="$direct"
          SEED="$seed" SPEC="$spec" SLURM_ARRAY_JOB_ID=direct SLURM_ARRAY_TASK_COUNT="$shards"
          SLURM_ARRAY_TASK_MIN=0 SLURM_ARRAY_TASK_MAX=$((shards - 1)))
for ((i = 0; i < shards; ++i)); do
  "${task_env[@]}" SLURM_ARRAY_TASK_ID="$i" SLURM_CPUS_PER_TASK=1 bash "$scripts/dataset.sbatch" \
    >"$work/direct-shard-$i.log" 2>&1 || { cat "$work/direct-shard-$i.log"; fail "dataset.sbatch, task $i, run directly"; }
done
grep -q -- '--workers 1 ' "$work/direct-shard-0.log" || fail "WORKERS did not default to SLURM_CPUS_PER_TASK"
env SGCAL="$sgcal" OUT="$direct" SHARDS="$shards" bash "$scripts/merge.sbatch" >"$work/direct-merge.log" 2>&1 ||
  { cat "$work/direct-merge.log"; fail "merge.sbatch run directly"; }
diff -r "$work/ref" "$direct/dataset" >"$work/direct-diff.txt" 2>&1 ||
  { head -20 "$work/direct-diff.txt"; fail "shards merged by the scripts differ from the single-process run"; }
"$sgcal" dataset verify "$direct/dataset" >/dev/null 2>&1 || fail "sgcal dataset verify on the directly merged dataset"
# A requeued task reruns the very same command: a finished shard says so and exits 0; so does the merge.
"${task_env[@]}" SLURM_ARRAY_TASK_ID=2 SLURM_RESTART_COUNT=1 bash "$scripts/dataset.sbatch" >"$work/direct-rerun.log" 2>&1 ||
  { cat "$work/direct-rerun.log"; fail "rerunning a finished task"; }
grep -q "already complete" "$work/direct-rerun.log" || { cat "$work/direct-rerun.log"; fail "a rerun finished shard did not say 'already complete'"; }
env SGCAL="$sgcal" OUT="$direct" SHARDS="$shards" bash "$scripts/merge.sbatch" >"$work/direct-remerge.log" 2>&1 ||
  { cat "$work/direct-remerge.log"; fail "rerunning merge.sbatch"; }
diff -r -q "$work/ref" "$direct/dataset" >/dev/null || fail "a rerun merge changed the dataset"
# Hostile values: refused with exit 2, never evaluated.
expect2() {
  local what=$1; shift
  "$@" >"$work/hostile.log" 2>&1; local rc=$?
  (( rc == 2 )) || { cat "$work/hostile.log"; fail "$what: exit $rc, expected 2"; }
}
# shellcheck disable=SC2016
{
  expect2 "COUNT with an arithmetic injection" "${task_env[@]}" COUNT='a[$(touch pwned)]' SLURM_ARRAY_TASK_ID=0 bash "$scripts/dataset.sbatch"
  expect2 "SLURM_ARRAY_TASK_ID with an arithmetic injection" "${task_env[@]}" SLURM_ARRAY_TASK_ID='x[$(touch pwned)]' bash "$scripts/dataset.sbatch"
  expect2 "SEED with a command substitution" "${task_env[@]}" SEED='1$(touch pwned)' SLURM_ARRAY_TASK_ID=0 bash "$scripts/dataset.sbatch"
  expect2 "a task outside the array" "${task_env[@]}" SLURM_ARRAY_TASK_ID="$shards" bash "$scripts/dataset.sbatch"
  expect2 "SHARDS with an arithmetic injection" env SGCAL="$sgcal" OUT="$direct" SHARDS='y[$(touch pwned)]' bash "$scripts/merge.sbatch"
  expect2 "submit.sh with a bad COUNT" env SGCAL="$sgcal" "$scripts/submit.sh" '8;touch pwned' "$work/x" 4
  expect2 "submit.sh with more shards than frames" env SGCAL="$sgcal" "$scripts/submit.sh" 2 "$work/x" 4
}
[[ ! -e $work/pwned && ! -e $direct/pwned ]] || fail "a value from the environment was evaluated (WORKDIR/pwned exists)"
echo "scripts run directly: $shards shards + merge identical to the single run, verify ok, rerun 'already complete', hostile values refused: $(since "$t") s"

# --------------------------------------------------------- 3. a real cluster
t=$(now)
skip() {
  echo "SKIP: the real SLURM path cannot run here: $*"
  echo "(the shard/merge scripts themselves were tested directly above: identical bytes)"
  exit 77
}
for c in munged munge unmunge slurmctld slurmd sbatch squeue sinfo scontrol scancel; do
  command -v "$c" >/dev/null 2>&1 || skip "no '$c' on PATH (Debian packages slurm-wlm and munge)"
done
node=$(hostname -s 2>/dev/null) || node=localhost
[[ $node =~ ^[A-Za-z0-9][A-Za-z0-9-]*$ ]] || node=localhost
user=$(id -un)
m=$work/munge r=$work/run s=$work/slurm
mkdir -p "$m" "$r" "$s/state" "$s/spool" "$s/log"
chmod 0700 "$m"
# munged wants a socket folder that everyone can traverse, every parent too; WORKDIR
# may lie in a private folder (/root/...): --force makes that a warning (all of
# this cluster's clients run as this user).
chmod 0755 "$r"

# munged: a fresh key in WORKDIR (never /etc/munge), its socket in WORKDIR.
if ! mungekey --create --keyfile="$m/munge.key" >/dev/null 2>&1; then
  dd if=/dev/urandom of="$m/munge.key" bs=1024 count=1 status=none || skip "cannot create a munge key"
fi
chmod 0600 "$m/munge.key"
sock=$r/munge.sock
munged -F --force --key-file="$m/munge.key" --socket="$sock" --pid-file="$r/munged.pid" \
  --log-file="$m/munged.log" --seed-file="$m/munged.seed" >"$m/munged.stderr" 2>&1 &
pids+=($!)
for ((i = 0; ; ++i)); do
  munge -n -S "$sock" 2>/dev/null | unmunge -S "$sock" >/dev/null 2>&1 && break
  kill -0 "${pids[0]}" 2>/dev/null || skip "munged exited: $(tail -n 3 "$m/munged.stderr" "$m/munged.log" 2>/dev/null | grep -iE 'error|fatal' | tail -n 2)"
  (( i < 50 )) || skip "munged gave no credential in 10 s: $(tail -n 2 "$m/munged.log" 2>/dev/null)"
  sleep 0.2
done

# Two free TCP ports for slurmctld and slurmd.
port_free() { ! (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null; }
port=$((20000 + (RANDOM % 20000) * 2))
for _ in $(seq 50); do port_free "$port" && port_free $((port + 1)) && break; port=$((20000 + (RANDOM % 20000) * 2)); done

# The node as slurmd sees it (CPUs, sockets, cores, threads, RealMemory).
hw=$(env -u SLURM_CONF slurmd -C 2>"$s/slurmd-C.stderr" | sed -n 's/^NodeName=[^ ]* //p' | head -n 1)
[[ $hw == *CPUs=* ]] || skip "'slurmd -C' cannot describe this node: $(head -n 2 "$s/slurmd-C.stderr")"
: >"$s/plugstack.conf"
cat >"$s/cgroup.conf" <<EOF
# Not used (proctrack/linuxproc, task/none, jobacct_gather/none); kept away from systemd anyway.
CgroupPlugin=autodetect
IgnoreSystemd=yes
EOF
cat >"$s/slurm.conf" <<EOF
# One-node test cluster of tests/dataset_slurm_test.sh; everything under $work.
ClusterName=sgcaltest
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$sock
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
MpiDefault=none
PlugStackConfig=$s/plugstack.conf
MailProg=/bin/true
ReturnToService=2
MinJobAge=600
KillWait=5
StateSaveLocation=$s/state
SlurmdSpoolDir=$s/spool
SlurmctldPidFile=$r/slurmctld.pid
SlurmdPidFile=$r/slurmd.pid
SlurmctldLogFile=$s/log/slurmctld.log
SlurmdLogFile=$s/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=debug
NodeName=$node NodeAddr=127.0.0.1 NodeHostname=$node $hw State=UNKNOWN
PartitionName=test Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$s/slurm.conf
unset SLURM_JOB_ID SLURM_JOBID SLURM_ARRAY_JOB_ID SLURM_ARRAY_TASK_ID SBATCH_PARTITION SBATCH_ACCOUNT SBATCH_QOS

log_reason() {  # the last error lines of a daemon's log
  grep -hE 'error|fatal|Unable|Couldn' "$@" 2>/dev/null | grep -vE 'pmix|MPI: Cannot create context|Could not open .*state|Trying backup state|No reservation state' | tail -n 3
}
slurmctld -D -c -i >"$s/log/slurmctld.stderr" 2>&1 &
pids+=($!)
for ((i = 0; ; ++i)); do
  scontrol ping 2>/dev/null | grep -q 'is UP' && break
  kill -0 "${pids[1]}" 2>/dev/null || skip "slurmctld exited: $(log_reason "$s/log/slurmctld.stderr" "$s/log/slurmctld.log")"
  (( i < 60 )) || skip "slurmctld not answering after 15 s: $(log_reason "$s/log/slurmctld.log")"
  sleep 0.25
done
slurmd -D -N "$node" >"$s/log/slurmd.stderr" 2>&1 &
pids+=($!)
for ((i = 0; ; ++i)); do
  state=$(sinfo -h -N -n "$node" -o %T 2>/dev/null)
  [[ $state == idle ]] && break
  kill -0 "${pids[2]}" 2>/dev/null || skip "slurmd exited: $(log_reason "$s/log/slurmd.stderr" "$s/log/slurmd.log")"
  (( i < 120 )) || skip "node $node is '$state' after 30 s, not idle: $(scontrol show node "$node" 2>/dev/null | grep -o 'Reason=.*'; log_reason "$s/log/slurmd.log")"
  sleep 0.25
done
echo "cluster: munged, slurmctld, slurmd up (node $node: $hw; ports $port-$((port + 1))): $(since "$t") s"

# Submit exactly as a user would, into a parent folder with a space and a % (sbatch --output patterns).
t=$(now)
out="$work/slurm out %j"
env -u WORKERS -u SHARDS SGCAL="$sgcal" CPUS_PER_TASK=1 "$scripts/submit.sh" "$count" "$out" "$shards" "$seed" "$spec" \
  >"$work/submit.out" 2>"$work/submit.err" || { cat "$work/submit.out" "$work/submit.err"; fail "submit.sh"; }
array_id=$(sed -n 's/^array_job=//p' "$work/submit.out")
merge_id=$(sed -n 's/^merge_job=//p' "$work/submit.out")
[[ $array_id =~ ^[0-9]+$ && $merge_id =~ ^[0-9]+$ ]] || { cat "$work/submit.out" "$work/submit.err"; fail "submit.sh printed no job ids"; }
jobs=("$array_id" "$merge_id")
wait_jobs() {  # until no job of this private cluster is left in the queue, at most $1 s
  local deadline=$((SECONDS + $1))
  while [[ -n $(squeue -h -o %i 2>/dev/null) ]]; do
    (( SECONDS < deadline )) || { squeue 2>&1; return 1; }
    sleep 0.5
  done
}
job_field() { scontrol -o show job "$1" 2>/dev/null | grep -o "$2=[^ ]*" | cut -d= -f2; }
wait_jobs 150 || fail "the array and merge jobs did not finish in 150 s"
slurm_s=$(since "$t")

states=$(job_field "$array_id" JobState | sort | uniq -c | sed 's/^ *//' | paste -sd, -)
if [[ $states != "$shards COMPLETED" ]]; then
  # Our script ran and failed (its log has its first line), or SLURM could not even start it.
  if grep -qs "dataset.sbatch: shard" "$out"/logs/shard-*.out; then
    tail -n 5 "$out"/logs/shard-*.out
    fail "array tasks: $states (expected $shards COMPLETED)"
  fi
  skip "the array tasks never started (states: $states; $(job_field "$array_id" Reason | sort -u | tr '\n' ' ')): $(log_reason "$s/log/slurmd.log" "$s/log/slurmctld.log")"
fi
[[ $(job_field "$merge_id" JobState) == COMPLETED ]] || { cat "$out/logs/merge.out" 2>/dev/null; fail "merge job: $(job_field "$merge_id" JobState) $(job_field "$merge_id" Reason)"; }
[[ $(job_field "$merge_id" Dependency) == "(null)" || -z $(job_field "$merge_id" Dependency) ]] || fail "merge job dependency left: $(job_field "$merge_id" Dependency)"
for ((i = 0; i < shards; ++i)); do
  grep -q "dataset.sbatch: shard $i/$shards on .* (job ${array_id}_$i, " "$out/logs/shard-$i.out" || { cat "$out/logs/shard-$i.out"; fail "no log of array task $i in $out/logs"; }
  grep -q -- "--workers 1 " "$out/logs/shard-$i.out" || fail "task $i: WORKERS did not default to --cpus-per-task (1)"
done
diff -r "$work/ref" "$out/dataset" >"$work/slurm-diff.txt" 2>&1 ||
  { head -20 "$work/slurm-diff.txt"; fail "the dataset merged by the SLURM jobs differs from the single-process run"; }
"$sgcal" dataset verify "$out/dataset" >/dev/null 2>&1 || fail "sgcal dataset verify on the SLURM-merged dataset"
grep -q "every checksum matches" "$out/logs/merge.out" || { cat "$out/logs/merge.out"; fail "merge.sbatch did not verify"; }
echo "slurm: array job $array_id ($shards tasks) + merge job $merge_id (afterok) in $slurm_s s: identical to the single run, verify ok"

# A requeued array task reruns the same command (restart count 1), appending to its log.
t=$(now)
scontrol requeue "${array_id}_1" >"$work/requeue.log" 2>&1 || { cat "$work/requeue.log"; fail "scontrol requeue ${array_id}_1"; }
# slurmctld holds a requeued job back (BeginTime, about 2 minutes); let it start now.
scontrol update JobId="${array_id}_1" StartTime=now >>"$work/requeue.log" 2>&1 || { cat "$work/requeue.log"; fail "scontrol update StartTime=now"; }
wait_jobs 150 || fail "the requeued task did not finish in 150 s"
[[ $(job_field "${array_id}_1" JobState) == COMPLETED ]] || fail "the requeued task: $(job_field "${array_id}_1" JobState)"
if ! grep -q "(job ${array_id}_1, restart 1)" "$out/logs/shard-1.out" || ! grep -q "already complete" "$out/logs/shard-1.out"; then
  cat "$out/logs/shard-1.out"; fail "the requeued task did not rerun into 'already complete'"
fi
diff -r -q "$work/ref" "$out/dataset" >/dev/null || fail "the dataset changed after a requeue"
echo "slurm: requeued task ${array_id}_1 reran into 'already complete': $(since "$t") s"
echo "PASS: the SLURM path (real slurmctld + slurmd) and the scripts run directly; total $(since "$t_start") s"
