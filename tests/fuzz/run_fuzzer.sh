#!/usr/bin/env bash
# Runs one libFuzzer program with the settings of README.md ("Measured runs"):
#   tests/fuzz/run_fuzzer.sh NAME [RUNS] [BUILD_DIR] [libFuzzer flags...]
# NAME: scene_yaml, observations, dataset or image; RUNS default 1000000;
# BUILD_DIR default build-fuzz (configured with SGCAL_BUILD_FUZZERS=ON).
# The working corpus starts as a copy of corpus/NAME; it and any reproducer go
# to BUILD_DIR/fuzz-work/NAME/{corpus,artifacts}, the log to
# BUILD_DIR/fuzz-work/NAME/log.txt (its last lines: runs, exec/s, cov, ft).
# Extra flags follow the defaults, e.g. "-fork=1 -ignore_timeouts=1" to go on
# past inputs that are only slow under the sanitizers.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
name=${1:?usage: run_fuzzer.sh NAME [RUNS] [BUILD_DIR] [flags...]}
shift
runs=1000000
if [ $# -gt 0 ] && [[ $1 =~ ^[0-9]+$ ]]; then runs=$1; shift; fi
build=$here/../../build-fuzz
if [ $# -gt 0 ] && [[ $1 != -* ]]; then build=$1; shift; fi
# Per target: the longest input, and flags (README.md says why).
declare -A max_len=([scene_yaml]=8192 [observations]=8192 [dataset]=8192 [image]=4096)
declare -A flags=([scene_yaml]="-entropic_scale_per_exec_time=1" [observations]="" [dataset]=""
                  [image]="-entropic_scale_per_exec_time=1 -detect_leaks=0 -close_fd_mask=2")
[ -n "${max_len[$name]:-}" ] || { echo "unknown target '$name' (scene_yaml, observations, dataset, image)" >&2; exit 2; }
fuzzer=$build/bin/${name}_fuzzer
[ -x "$fuzzer" ] || { echo "$fuzzer: not built (ninja -C $build ${name}_fuzzer)" >&2; exit 2; }
work=$build/fuzz-work/$name
mkdir -p "$work/corpus" "$work/artifacts"
cp -n "$here/corpus/$name"/* "$work/corpus/" 2>/dev/null || true
export LSAN_OPTIONS="suppressions=$here/lsan.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
# shellcheck disable=SC2086  # the per-target flags are words
"$fuzzer" -runs="$runs" -max_len="${max_len[$name]}" -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 \
  -artifact_prefix="$work/artifacts/" ${flags[$name]} "$@" "$work/corpus" 2>&1 | tee "$work/log.txt"
