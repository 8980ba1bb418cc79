#!/usr/bin/env bash
# Builds and runs every test: the optimised build with warnings as errors
# (preset "ci"), the build without the renderer (preset "norender":
# SGCAL_BUILD_RENDER=OFF, what a lab calibrating real images needs, no
# OpenGL), then the AddressSanitizer + UndefinedBehaviorSanitizer build
# (preset "asan"; LeakSanitizer is off there: Mesa's llvmpipe worker threads,
# alive at exit, make its final scan crash). Installs missing Debian packages
# first (scripts/setup.sh).
# Set SGCAL_SKIP_ASAN=1 to run only the first.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
jobs=$(nproc 2>/dev/null || echo 2)
scripts/setup.sh
start=$(date +%s)
presets=(ci norender)
[ "${SGCAL_SKIP_ASAN:-0}" = 1 ] || presets+=(asan)
for preset in "${presets[@]}"; do
  echo "== test.sh: preset $preset: configure, build, test" >&2
  cmake --preset "$preset" >/dev/null
  cmake --build --preset "$preset" -j "$jobs"
  ctest --preset "$preset" -j "$jobs"
done
echo "== test.sh: all tests passed in $(( $(date +%s) - start )) s" >&2
