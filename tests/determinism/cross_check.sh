#!/usr/bin/env bash
# Cross-CPU and cross-architecture determinism check (run by ./test.sh).
#
# Runs the determinism probe (tests/determinism/determinism_probe.cpp: physics core, tuning,
# driver, replay, track loader; nothing else) from these builds:
#   x86-64   -march=x86-64 (baseline: no FMA, no AVX). The native build is that build when its
#            compiler's default is x86-64 and it has no -march flag; else it is built here.
#   nofma    the native build's binary on an emulated CPU without FMA or AVX (qemu-x86_64 -cpu
#            Nehalem), where glibc's libm would pick its non-FMA code
#   native   -march=native (AVX2, FMA instructions), only when this CPU has FMA (else skipped)
#   aarch64  Debian's g++-aarch64-linux-gnu, run under qemu-aarch64
# in build-cross/<variant>/ (probe only), and checks, for each: the golden drive gives
# tests/golden/gym_drive.golden (state hash and every snapshot CRC), and (except nofma, whose
# emulation is slow) a recording made by the native daemon (tunesim-server, driven by the tunesim
# CLI) verifies (every recorded CRC re-computed) with the same final state hash and CRC list as
# the native probe reports; natively run builds also verify the native probe's golden recording.
# Exit 0 when all agree; 1 on any difference, naming the build and the first differing line.
# Environment: TUNESIM_BUILD_DIR (native build, default build), TUNESIM_CROSS_DIR (default
# build-cross), TUNESIM_CROSS_VARIANTS (default "x86-64 nofma native aarch64").
set -euo pipefail
cd "$(dirname "$0")/../.."
native_build=${TUNESIM_BUILD_DIR:-build}
cross_root=${TUNESIM_CROSS_DIR:-build-cross}
variants=${TUNESIM_CROSS_VARIANTS:-x86-64 nofma native aarch64}
golden=tests/golden/gym_drive.golden
work=$cross_root/work
start_s=$SECONDS

./scripts/cross_deps.sh
rm -rf "$work"
mkdir -p "$work"
launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi

fail() {
  echo "cross check: FAILED: $*" >&2
  exit 1
}
# Report lines without the '#' comments (which name the build).
strip() { grep -v '^#' "$1"; }
same_report() {  # expected actual what
  if ! diff -q <(strip "$1") <(strip "$2") >/dev/null; then
    echo "--- $1 vs $2 (first differences):" >&2
    diff <(strip "$1") <(strip "$2") | head -6 >&2
    fail "$3"
  fi
}

# --- native build: probe, daemon and CLI (already built by ./test.sh; only relinks if needed)
cmake --build "$native_build" --target tunesim-determinism-probe tunesim-server tunesim >"$work/main.build.log" 2>&1 ||
  { tail -20 "$work/main.build.log"; fail "native build"; }
probe="$native_build/bin/tunesim-determinism-probe"
"$probe" drive --record "$work/golden.tsr" >"$work/ref.drive"
"$probe" check "$golden" >/dev/null || fail "the native build does not reproduce $golden (see ctest determinism.golden)"

# A recording made by the real daemon: paused start, CLI inputs and a retune, steps, SAVE.
port=$((7800 + $$ % 150))
url="udpm://239.255.76.67:${port}?ttl=0"
instance="detcross$$"
cli=("$native_build/bin/tunesim" --lcm-url "$url" --instance "$instance" --insecure --timeout 5)
mkdir -p "$work/data"
"$native_build/bin/tunesim-server" --lcm-url "$url" --instance "$instance" --insecure --render false \
  --paused --data-dir "$work/data" --log-level warn >"$work/daemon.log" 2>&1 &
daemon_pid=$!
trap 'kill "$daemon_pid" 2>/dev/null || true' EXIT
for _ in $(seq 50); do
  "${cli[@]}" --timeout 0.2 status >/dev/null 2>&1 && break
  sleep 0.1
done
"${cli[@]}" input --throttle 0.8 --steer 0.05 >/dev/null
"${cli[@]}" step 8000 >/dev/null
sleep 0.5
"${cli[@]}" tune set suspension.damping_factor=0.7 tyre.friction_coefficient=0.95 >/dev/null
"${cli[@]}" input --throttle 0.4 --steer -0.3 --brake 0.1 >/dev/null
"${cli[@]}" step 8000 >/dev/null
sleep 0.5
"${cli[@]}" save daemon.tsr >/dev/null
kill "$daemon_pid"
wait "$daemon_pid" 2>/dev/null || true
trap - EXIT
[ -f "$work/data/daemon.tsr" ] || fail "the daemon wrote no recording (log: $work/daemon.log)"
cp "$work/data/daemon.tsr" "$work/daemon.tsr"
"$probe" verify "$work/golden.tsr" >"$work/ref.verify.golden" || fail "native verify of the golden recording"
"$probe" verify "$work/daemon.tsr" >"$work/ref.verify.daemon" || fail "native verify of the daemon recording"
echo "cross check: native build: $(grep -m1 '^# build' "$work/ref.drive" | cut -c10-)"
echo "cross check: daemon recording: $(grep -m1 '^verified' "$work/ref.verify.daemon")"

# --- the other builds
has_fma() { grep -qw fma /proc/cpuinfo; }
# The native build is the baseline build: compiler default -march=x86-64 and no -march flag.
native_is_baseline() {
  local cxx flags
  cxx=$(sed -n 's/^CMAKE_CXX_COMPILER:[A-Z]*=//p' "$native_build/CMakeCache.txt")
  flags=$(sed -n 's/^CMAKE_CXX_FLAGS:[A-Z]*=//p' "$native_build/CMakeCache.txt")
  [[ "$flags" != *-march* ]] && "$cxx" -Q --help=target 2>/dev/null | grep -Eq '^[[:space:]]+-march=[[:space:]]+x86-64$'
}
for v in $variants; do
  runner=()
  dir="$cross_root/$v"
  case "$v" in
    x86-64)
      if native_is_baseline; then
        echo "cross check: x86-64 is the native build (compiler default -march=x86-64, no -march flag): no FMA/AVX code, checked above"
        continue
      fi
      flags=(-DCMAKE_CXX_FLAGS=-march=x86-64 -DCMAKE_C_FLAGS=-march=x86-64) ;;
    nofma)
      dir=$native_build  # same binary, emulated CPU
      runner=(qemu-x86_64 -cpu Nehalem) ;;
    native)
      if ! has_fma; then
        echo "cross check: SKIPPED -march=native: this CPU has no FMA (no 'fma' flag in /proc/cpuinfo)"
        continue
      fi
      flags=(-DCMAKE_CXX_FLAGS=-march=native -DCMAKE_C_FLAGS=-march=native) ;;
    aarch64)
      flags=(-DCMAKE_TOOLCHAIN_FILE="$PWD/tests/determinism/aarch64-linux-gnu.cmake")
      runner=(qemu-aarch64) ;;
    *) fail "unknown variant '$v' (x86-64, native, aarch64)" ;;
  esac
  t0=$SECONDS
  if [ "$v" != nofma ] && [ ! -f "$dir/build.ninja" ]; then
    cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DTUNESIM_PROBE_ONLY=ON -DTUNESIM_BENCH=OFF \
      "${launcher[@]}" "${flags[@]}" >"$work/$v.configure.log" 2>&1 ||
      { tail -20 "$work/$v.configure.log"; rm -rf "$dir"; fail "configure $v"; }
  fi
  if [ "$v" != nofma ]; then
    cmake --build "$dir" --target tunesim-determinism-probe >"$work/$v.build.log" 2>&1 ||
      { tail -20 "$work/$v.build.log"; fail "build $v"; }
  fi
  t1=$SECONDS
  p=("${runner[@]}" "$dir/bin/tunesim-determinism-probe")
  "${p[@]}" drive >"$work/$v.drive" || fail "$v: golden drive did not run"
  same_report "$golden" "$work/$v.drive" "$v: the golden drive differs from $golden"
  if [ "$v" = nofma ]; then  # emulating x86 is slow: the golden drive only (its CRCs are pinned)
    echo "cross check: nofma agrees: golden hash $(grep '^state_hash' "$work/$v.drive" | cut -d' ' -f2)," \
      "$(grep -c '^crc' "$work/$v.drive") CRCs equal (run $((SECONDS - t1)) s)"
    continue
  fi
  # Under emulation the golden recording is not verified again: its CRCs are the drive's, checked above.
  if [ ${#runner[@]} -eq 0 ]; then
    "${p[@]}" verify "$work/golden.tsr" >"$work/$v.verify.golden" || fail "$v: the native golden recording does not verify"
    same_report "$work/ref.verify.golden" "$work/$v.verify.golden" "$v: golden recording verify report differs from native"
  fi
  "${p[@]}" verify "$work/daemon.tsr" >"$work/$v.verify.daemon" || fail "$v: the native daemon's recording does not verify"
  same_report "$work/ref.verify.daemon" "$work/$v.verify.daemon" "$v: daemon recording verify report differs from native"
  echo "cross check: $v agrees: golden hash $(grep '^state_hash' "$work/$v.drive" | cut -d' ' -f2)," \
    "$(grep -c '^crc' "$work/$v.drive") + $(cat "$work/$v.verify.golden" 2>/dev/null | grep -c '^crc') + $(grep -c '^crc' "$work/$v.verify.daemon") CRCs equal" \
    "(build $((t1 - t0)) s, run $((SECONDS - t1)) s)"
done
echo "cross check: OK in $((SECONDS - start_s)) s"
