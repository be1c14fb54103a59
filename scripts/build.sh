#!/usr/bin/env bash
# Configures (once) and builds tunesim into build/ (or $TUNESIM_BUILD_DIR) with CMake + Ninja.
#   scripts/build.sh [CMAKE_CONFIGURE_ARGS...] [--target TARGET...]
# Without --target everything is built (programs, tests, benches); with it only those targets
# and what they need (run.sh builds just the programs it runs).
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${TUNESIM_BUILD_DIR:-build}
build_type=${TUNESIM_BUILD_TYPE:-Release}
configure_args=()
targets=()
while [ $# -gt 0 ]; do
  if [ "$1" = --target ]; then
    shift
    targets=("$@")
    break
  fi
  configure_args+=("$1")
  shift
done
if [ ! -f "$build_dir/build.ninja" ]; then
  cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE="$build_type" "${configure_args[@]}"
fi
if [ ${#targets[@]} -gt 0 ]; then
  cmake --build "$build_dir" -j "$(nproc)" --target "${targets[@]}"
else
  cmake --build "$build_dir" -j "$(nproc)"
fi
