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
# With ccache (deps/debian-packages.txt), the norender build reuses what the ci build compiled with the same
# flags (scenes, io, vision, calib, their tests); the cache lives in build-ccache/, ignored by git like every
# build folder.
launcher=()
if command -v ccache >/dev/null 2>&1; then
  export CCACHE_DIR="$PWD/build-ccache" CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=1
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)  # the project is C++ only
fi
for preset in "${presets[@]}"; do
  echo "== test.sh: preset $preset: configure, build, test" >&2
  cmake --preset "$preset" "${launcher[@]}" >/dev/null
  cmake --build --preset "$preset" -j "$jobs"
  ctest --preset "$preset" -j "$jobs"
done
[ ${#launcher[@]} -eq 0 ] || ccache --show-stats >&2 || true
echo "== test.sh: all tests passed in $(( $(date +%s) - start )) s" >&2
