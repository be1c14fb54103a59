#!/usr/bin/env bash
# Configures (once) and builds tunesim into build/ (or $TUNESIM_BUILD_DIR) with CMake + Ninja.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${TUNESIM_BUILD_DIR:-build}
build_type=${TUNESIM_BUILD_TYPE:-Release}
if [ ! -f "$build_dir/build.ninja" ]; then
  cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE="$build_type" "$@"
fi
cmake --build "$build_dir" -j "$(nproc)"
