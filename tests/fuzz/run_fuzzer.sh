#!/usr/bin/env bash
# Runs one libFuzzer program on a copy of its committed corpus (README.md):
#   tests/fuzz/run_fuzzer.sh NAME [RUNS] [BUILD_DIR] [extra libFuzzer flags...]
# NAME: scene_yaml, observations, dataset or image; RUNS default 1000000;
# BUILD_DIR default build-fuzz (configured with SGCAL_BUILD_FUZZERS=ON).
# The growing corpus and any crash go to BUILD_DIR/fuzz-work/NAME/{corpus,artifacts};
# the log to BUILD_DIR/fuzz-work/NAME/log.txt (its last lines: runs, exec/s, cov, ft).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
name=${1:?usage: run_fuzzer.sh NAME [RUNS] [BUILD_DIR] [flags...]}
runs=${2:-1000000}
build=${3:-$here/../../build-fuzz}
shift $(( $# < 3 ? $# : 3 ))
declare -A max_len=([scene_yaml]=8192 [observations]=8192 [dataset]=8192 [image]=4096)
[ -n "${max_len[$name]:-}" ] || { echo "unknown target '$name'" >&2; exit 2; }
fuzzer=$build/bin/${name}_fuzzer
[ -x "$fuzzer" ] || { echo "$fuzzer: not built (ninja -C $build ${name}_fuzzer)" >&2; exit 2; }
work=$build/fuzz-work/$name
mkdir -p "$work/corpus" "$work/artifacts"
cp -n "$here/corpus/$name"/* "$work/corpus/" 2>/dev/null || true
export LSAN_OPTIONS="suppressions=$here/lsan.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
"$fuzzer" -runs="$runs" -max_len="${max_len[$name]}" -rss_limit_mb=2048 -timeout=10 \
  -print_final_stats=1 -artifact_prefix="$work/artifacts/" "$@" "$work/corpus" 2>&1 | tee "$work/log.txt"
