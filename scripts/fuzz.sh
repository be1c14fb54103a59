#!/usr/bin/env bash
# Builds the libFuzzer harnesses of tests/fuzz (clang-14, ASan + UBSan) in build-fuzz/, replays
# every kept input (tests/fuzz/corpus/<harness>/, crash regressions included) and the generated
# seeds, then fuzzes each harness for FUZZ_SECONDS seconds (default 10). Non-zero exit on any
# crash, leak, timeout or sanitizer report; what failed is kept in build-fuzz/fuzz-artifacts/.
#   scripts/fuzz.sh [HARNESS...]        e.g. scripts/fuzz.sh messages replay_file
# Env: FUZZ_SECONDS, FUZZ_RUNS (instead of seconds: executions per harness), FUZZ_BUILD_DIR.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${FUZZ_BUILD_DIR:-build-fuzz}
seconds=${FUZZ_SECONDS:-10}
if [ ! -f "$build_dir/build.ninja" ]; then
  launcher=()
  if command -v ccache >/dev/null; then
    launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
  fi
  CC=clang-14 CXX=clang++-14 cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DTUNESIM_FUZZ=ON "${launcher[@]}" >/dev/null
fi
cmake --build "$build_dir" --target fuzz_all -j "$(nproc)"

seeds="$build_dir/fuzz-seeds"
rm -rf "$seeds"
"$build_dir/fuzz/fuzz_make_seeds" "$seeds" "$PWD"

harnesses=("$@")
if [ ${#harnesses[@]} -eq 0 ]; then
  for b in "$build_dir"/fuzz/fuzz_*; do
    h=${b##*/fuzz_}
    [ "$h" = make_seeds ] || harnesses+=("$h")
  done
fi

# Inputs of a harness: its kept corpus, the generated seeds and, for the text formats, the
# project's own files of that kind.
corpus_dirs() {
  local h=$1
  [ -d "tests/fuzz/corpus/$h" ] && echo "tests/fuzz/corpus/$h"
  [ -d "$seeds/$h" ] && echo "$seeds/$h"
  case $h in
    tuning_toml) echo data/tunings ;;
    track_toml) echo data/tracks ;;
    manoeuvre_toml) echo data/manoeuvres ;;
    script) echo clients/scripts ;;
  esac
}

failed=0
for h in "${harnesses[@]}"; do
  bin="$build_dir/fuzz/fuzz_$h"
  mapfile -t dirs < <(corpus_dirs "$h")
  work="$build_dir/fuzz-work/$h"
  art="$build_dir/fuzz-artifacts/$h"
  mkdir -p "$work" "$art"
  log="$build_dir/fuzz-work/$h.log"
  # 1. Every kept input, one by one (a crash regression fails here, naming the file).
  mapfile -t files < <(find "${dirs[@]}" -type f ! -name 'README*' | sort)
  if [ ${#files[@]} -gt 0 ] && ! "$bin" -rss_limit_mb=2048 -timeout=20 "${files[@]}" >"$log" 2>&1; then
    echo "fuzz: $h: a kept input fails (see $log):"
    grep -E "ERROR|SUMMARY|Running:" "$log" | tail -5
    failed=1
    continue
  fi
  # 2. Bounded fuzzing from the kept inputs; new inputs go to $work, never into the source tree.
  limit=(-max_total_time="$seconds")
  [ -n "${FUZZ_RUNS:-}" ] && limit=(-runs="$FUZZ_RUNS")
  if ! "$bin" "${limit[@]}" -rss_limit_mb=2048 -timeout=20 -print_final_stats=1 \
      -artifact_prefix="$art/" "$work" "${dirs[@]}" >"$log" 2>&1; then
    echo "fuzz: $h: FAILED (see $log; input kept in $art/):"
    grep -E "ERROR|SUMMARY|Test unit written" "$log" | tail -5
    failed=1
    continue
  fi
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
  cov=$(grep -oE 'cov: [0-9]+ ft: [0-9]+' "$log" | tail -1)
  echo "fuzz: $h: ${#files[@]} kept inputs replayed, $execs executions, $cov"
done
exit $failed
