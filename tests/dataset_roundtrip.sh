#!/usr/bin/env bash
# dataset_roundtrip.sh SGCAL WORKDIR [SEED]
# `sgcal dataset` end to end on a small fast spec:
#  - 1 worker and 2 workers give the same bytes; `verify` passes;
#  - 2 shards (and 3 shards) merged give the bytes of one run (diff -r);
#  - kill -9 at seeded random moments, then the same command again: finished,
#    byte-identical to the uninterrupted run, no stray temporary file;
#  - a damaged file makes `verify` exit 1 naming it;
#  - bad input (shards 3/2 and 0/0, a spec with an unknown key or min > max, a
#    folder holding other files or another dataset, merging shards of
#    different seeds or an incomplete set) exits 2 naming the field, and
#    leaves what was there untouched.
set -u
sgcal=$1; work=$2; seed=${3:-1}
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
spec=$work/spec.yaml
cat > "$spec" <<'EOF'
cameras: {width: 160, height: 120}
render: {samples_per_pixel: 2, shading: flat}
EOF
N=12
run() { "$sgcal" -q dataset --count "$N" --seed 7 --randomize "$spec" "$@"; }

run --workers 1 --out "$work/one" >/dev/null || fail "the 1-worker run failed"
run --workers 2 --out "$work/two" >/dev/null || fail "the 2-worker run failed"
diff -r -q "$work/one" "$work/two" || fail "1 and 2 workers differ"
"$sgcal" -q dataset verify "$work/one" >/dev/null || fail "verify of a fresh dataset failed"
frames=$(ls "$work/one/images" | wc -l)
[ "$frames" = "$N" ] || fail "expected $N images, got $frames"
echo "workers 1 and 2: identical bytes; verify: ok ($N frames)"

# Shards: 2 and 3 of them, merged, against the single run.
for K in 2 3; do
  shards=()
  for ((I = 0; I < K; ++I)); do
    run --workers 1 --shard "$I/$K" --out "$work/k$K/shard-$I" >/dev/null || fail "shard $I/$K failed"
    "$sgcal" -q dataset verify "$work/k$K/shard-$I" >/dev/null || fail "verify of shard $I/$K failed"
    shards+=("$work/k$K/shard-$I")
  done
  # Any order on the command line.
  "$sgcal" -q dataset merge --out "$work/k$K/merged" $(printf '%s\n' "${shards[@]}" | sort -r) >/dev/null ||
    fail "merge of $K shards failed"
  diff -r -q "$work/one" "$work/k$K/merged" || fail "$K shards merged differ from one run"
  echo "$K shards merged: identical to one run"
done

# Resuming: a finished folder is left alone, an interrupted one is finished.
out=$(run --out "$work/one" 2>&1) || fail "rerun on a finished dataset failed: $out"
grep -q "already complete" <<<"$out" || fail "rerun on a finished dataset did not say so: $out"
N=48
run --workers 2 --out "$work/ref48" >/dev/null 2>&1 || fail "the 48-frame reference failed"
# Kill points: once at a seeded moment of the start-up (0.05-0.6 s), then when a seeded number of frames
# (1..N-2) is done, plus a seeded extra delay of 0-50 ms so the kill lands inside a frame's writing.
targets=$(awk -v s="$seed" -v n="$N" 'BEGIN { srand(s); for (i = 0; i < 4; ++i) printf "%d:%.3f ", 1 + int((n - 2) * rand()), 0.05 * rand() }')
k=0
for t in startup $targets; do
  k=$((k + 1))
  dir=$work/kill$k
  # sgcal itself in the background (not the run function: kill -9 would hit a subshell and leave sgcal running).
  "$sgcal" -q dataset --count "$N" --seed 7 --randomize "$spec" --workers 2 --out "$dir" >/dev/null 2>&1 &
  pid=$!
  if [ "$t" = startup ]; then
    sleep "$(awk -v s="$seed" 'BEGIN { srand(s + 99); printf "%.3f", 0.05 + 0.55 * rand() }')"
  else
    frames=${t%%:*}
    for ((w = 0; w < 600; ++w)); do  # at most 30 s
      [ "$(ls "$dir/truth" 2>/dev/null | grep -c '\.json$')" -ge "$frames" ] && break
      kill -0 "$pid" 2>/dev/null || break
      sleep 0.05
    done
    sleep "${t##*:}"
  fi
  kill -9 "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
  done_before=$(ls "$dir/truth" 2>/dev/null | grep -c '\.json$')
  run --workers 2 --out "$dir" >/dev/null 2>&1 || fail "the run after kill -9 ($t) failed"
  diff -r -q "$work/ref48" "$dir" || fail "killed ($t) then resumed differs from the uninterrupted run"
  stray=$(find "$dir" -name '.*' ! -name '.' | head -3)
  [ -z "$stray" ] || fail "killed ($t), resumed: stray files $stray"
  echo "kill -9 at $t ($done_before of $N frames done), resumed: identical to the uninterrupted run, nothing stray"
done
# Two writers on one folder: the second is refused while the first runs, and the first finishes intact.
"$sgcal" -q dataset --count "$N" --seed 7 --randomize "$spec" --workers 1 --out "$work/busy" >/dev/null 2>&1 &
pid=$!
for ((w = 0; w < 600; ++w)); do [ -e "$work/busy/.sgcal-dataset-run.json" ] && break; sleep 0.02; done
out=$(run --out "$work/busy" 2>&1); rc=$?
wait "$pid" || fail "the first writer failed"
if [ $rc = 2 ]; then
  grep -q "another sgcal is writing this folder" <<<"$out" || fail "the second writer's message: $out"
  echo "a second writer on a busy folder: refused (exit 2)"
else  # the first writer may have finished before the second started: then the second found it complete
  grep -q "already complete" <<<"$out" || fail "the second writer: exit $rc: $out"
  echo "a second writer on a busy folder: the first had finished (already complete)"
fi
diff -r -q "$work/ref48" "$work/busy" || fail "the folder written while a second writer was refused differs"
N=12

# verify finds damage.
cp -r "$work/one" "$work/damaged"
printf 'x' >> "$work/damaged/images/000003.png"
out=$("$sgcal" dataset verify "$work/damaged" 2>&1); rc=$?
[ $rc = 1 ] || fail "verify of a damaged dataset: exit $rc, expected 1"
grep -q "images/000003.png does not match its checksum" <<<"$out" || fail "verify did not name the damaged file: $out"
rm "$work/damaged/masks/000004.png"; touch "$work/damaged/truth/extra.json"
out=$("$sgcal" dataset verify "$work/damaged" 2>&1)
grep -q "masks/000004.png is missing" <<<"$out" || fail "verify did not name the missing file: $out"
grep -q "truth/extra.json: not in the manifest" <<<"$out" || fail "verify did not name the unlisted file: $out"
echo "verify: a changed, a missing and an unlisted file named, exit 1"

# Bad input: exit 2, the message names the field, nothing changed.
expect2() {  # expect2 "message part" args...
  local want=$1; shift
  local out rc
  out=$("$sgcal" "$@" 2>&1); rc=$?
  [ $rc = 2 ] || fail "'$*': exit $rc, expected 2 ($out)"
  grep -qF -- "$want" <<<"$out" || fail "'$*': message lacks '$want': $out"
}
expect2 "--shard" dataset --count 4 --shard 3/2 --out "$work/bad"
expect2 "--shard" dataset --count 4 --shard 0/0 --out "$work/bad"
expect2 "--shard" dataset --count 4 --shard 1/x --out "$work/bad"
expect2 "--count" dataset --count 0 --out "$work/bad"
[ ! -e "$work/bad" ] || fail "a refused run created its --out folder"
printf 'lighting:\n  intensity: 2\n' > "$work/unknown.yaml"
expect2 "unknown.yaml: field 'lighting.intensity' (line 2)" dataset --count 4 --randomize "$work/unknown.yaml" --out "$work/bad"
printf 'platform: {size_m: [1.0, 0.5]}\n' > "$work/minmax.yaml"
expect2 "field 'platform.size_m'" dataset --count 4 --randomize "$work/minmax.yaml" --out "$work/bad"
[ ! -e "$work/bad" ] || fail "a refused spec created its --out folder"
mkdir -p "$work/other"; echo keep > "$work/other/notes.txt"
expect2 "not empty (it holds 'notes.txt'" dataset --count 4 --randomize "$spec" --out "$work/other"
[ "$(ls -A "$work/other")" = notes.txt ] && [ "$(cat "$work/other/notes.txt")" = keep ] || fail "the other folder was changed"
before=$(cd "$work/one" && find . -type f -exec sha256sum {} + | sort | sha256sum)
expect2 "holds another dataset (field 'seed'" dataset --count 12 --seed 8 --randomize "$spec" --out "$work/one"
expect2 "holds another dataset (field 'count'" dataset --count 13 --seed 7 --randomize "$spec" --out "$work/one"
after=$(cd "$work/one" && find . -type f -exec sha256sum {} + | sort | sha256sum)
[ "$before" = "$after" ] || fail "a refused run changed the dataset it refused"
"$sgcal" -q dataset --count 12 --seed 8 --randomize "$spec" --shard 1/2 --out "$work/seed8-1" >/dev/null || fail "seed 8 shard"
expect2 "field 'run.seed'" dataset merge --out "$work/bad" "$work/k2/shard-0" "$work/seed8-1"
printf 'cameras: {width: 160, height: 120}\nrender: {samples_per_pixel: 3, shading: flat}\n' > "$work/spec3.yaml"
"$sgcal" -q dataset --count 12 --seed 7 --randomize "$work/spec3.yaml" --shard 1/2 --out "$work/spec3-1" >/dev/null || fail "spec3 shard"
expect2 "field 'run.spec_sha256'" dataset merge --out "$work/bad" "$work/k2/shard-0" "$work/spec3-1"
expect2 "missing shard 1" dataset merge --out "$work/bad" "$work/k3/shard-0" "$work/k3/shard-2"
expect2 "each shard once" dataset merge --out "$work/bad" "$work/k2/shard-0" "$work/k2/shard-0"
expect2 "a dataset with no shard" dataset merge --out "$work/bad" "$work/one"
expect2 "not empty" dataset merge --out "$work/other" "$work/k2/shard-0" "$work/k2/shard-1"
[ ! -e "$work/bad" ] || fail "a refused merge created its --out folder"
echo "bad input: 17 cases exit 2 naming the field; nothing written or changed"
echo "dataset roundtrip: all checks passed"
