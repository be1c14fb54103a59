#!/usr/bin/env bash
# Sanitizer runs (too slow for ./test.sh; run by hand or in a nightly job):
#   scripts/sanitize.sh asan   whole test suite built with ASan + UBSan in build-asan/
#   scripts/sanitize.sh tsan   the daemon's integration tests (tunesim-server and the clients
#                              built with TSan, tests/integration/server) in build-tsan/
#   scripts/sanitize.sh asan -R Server    extra arguments go to ctest
# Any sanitizer report stops the reporting process (halt_on_error), so its test fails; the
# reports are in the ctest output. Builds at nice 10, since a sanitized build is large.
set -euo pipefail
cd "$(dirname "$0")/.."
kind=${1:-}
shift || true
launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
case $kind in
  asan)
    dir=build-asan
    opts=(-DTUNESIM_SANITIZE=ON -DTUNESIM_BENCH=OFF)
    targets=(all)
    export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0:halt_on_error=1}
    export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/scripts/lsan.supp:print_suppressions=0}
    export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
    ctest_args=("$@")
    ;;
  tsan)
    dir=build-tsan
    opts=(-DTUNESIM_TSAN=ON -DTUNESIM_BENCH=OFF)
    targets=(tunesim-server tunesim test_integration_server)
    export TSAN_OPTIONS=${TSAN_OPTIONS:-halt_on_error=1:second_deadlock_stack=1:suppressions=$PWD/scripts/tsan.supp}
    ctest_args=("$@")
    ;;
  *)
    echo "usage: scripts/sanitize.sh asan|tsan [ctest arguments]" >&2
    exit 2
    ;;
esac
./scripts/deps.sh
if [ "$kind" = asan ]; then  # the MCAP tests read files back with the venv's mcap package
  TUNESIM_VENV="$PWD/$dir/venv" ./scripts/python_env.sh >/dev/null
  ./scripts/web_deps.sh >/dev/null
fi
if [ ! -f "$dir/build.ninja" ]; then
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "${opts[@]}" "${launcher[@]}"
fi
nice -n 10 cmake --build "$dir" -j "$(nproc)" --target "${targets[@]}"
if [ "$kind" = tsan ]; then
  # The one test executable whose tests start the daemon: run it whole (gtest arguments allowed).
  nice -n 10 "$dir/tests/test_integration_server" "${ctest_args[@]}"
else
  nice -n 10 ctest --test-dir "$dir" --output-on-failure -j "$(nproc)" --timeout 1200 "${ctest_args[@]}"
fi
