#!/usr/bin/env bash
# What deterministic math costs: tunesim-bench built with SLEEF (build/, the default) against the
# same revision built with libm (build-libm/, -DTUNESIM_LIBM_MATH=ON, only for this comparison),
# run alternately so both see the same machine load. Prints each run and the medians.
# Usage: bench/math_ab_bench.sh [ROUNDS (default 5)] [TICKS per run (default 200000)]
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-5}
ticks=${2:-200000}
sleef_build=${TUNESIM_BUILD_DIR:-build}
libm_build=${TUNESIM_LIBM_BUILD_DIR:-build-libm}
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
if [ ! -f "$libm_build/build.ninja" ]; then
  cmake -S . -B "$libm_build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DTUNESIM_LIBM_MATH=ON -DTUNESIM_TESTS=OFF \
    "${launcher[@]}" >/dev/null
fi
cmake --build "$sleef_build" --target tunesim-bench >/dev/null
cmake --build "$libm_build" --target tunesim-bench >/dev/null

field() { python3 -c "import json,sys; print(json.load(sys.stdin)['$1'])"; }
declare -A wall cpu
for r in $(seq "$rounds"); do
  for b in sleef libm; do
    dir=$sleef_build
    [ "$b" = libm ] && dir=$libm_build
    out=$("$dir/bin/tunesim-bench" --ticks "$ticks" --repeats 1 --json)
    w=$(field ticks_per_s <<<"$out")
    c=$(field cpu_ticks_per_s <<<"$out")
    wall[$b]+="$w "
    cpu[$b]+="$c "
    printf 'round %d %-5s %s: %8.0f ticks/s wall, %8.0f per CPU second\n' "$r" "$b" "$(field math <<<"$out")" "$w" "$c"
  done
done
median() { tr ' ' '\n' | grep -v '^$' | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
for b in sleef libm; do
  printf 'median %-5s: %8.0f ticks/s wall, %8.0f per CPU second (%d runs of %d ticks)\n' "$b" \
    "$(median <<<"${wall[$b]}")" "$(median <<<"${cpu[$b]}")" "$rounds" "$ticks"
done
python3 - "$(median <<<"${cpu[sleef]}")" "$(median <<<"${cpu[libm]}")" "$(median <<<"${wall[sleef]}")" "$(median <<<"${wall[libm]}")" <<'EOF'
import sys
cs, cl, ws, wl = map(float, sys.argv[1:])
print(f"SLEEF vs libm: {100 * (cl / cs - 1):+.1f} % CPU time per tick, {100 * (wl / ws - 1):+.1f} % wall time per tick")
EOF
