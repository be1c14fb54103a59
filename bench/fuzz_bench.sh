#!/usr/bin/env bash
# Fuzzing bench: runs each libFuzzer harness (build-fuzz/, built by scripts/fuzz.sh) for
# FUZZ_BENCH_RUNS executions (default 10 million), one after another at nice 19, starting
# from the kept corpus and the generated seeds, and prints a Markdown table of executions, wall
# time, executions per second and coverage (cov = covered edges, ft = features) per harness.
# Fails if a harness finds a crash (input kept in build-fuzz/fuzz-artifacts/<harness>/).
#   bench/fuzz_bench.sh [HARNESS...]
# FUZZ_BENCH_SECONDS=N also bounds each harness by time, whichever limit comes first (a busy
# machine); the table's executions then say how far each harness got.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${FUZZ_BUILD_DIR:-build-fuzz}
runs=${FUZZ_BENCH_RUNS:-10000000}
FUZZ_SECONDS=1 ./scripts/fuzz.sh "$@" >/dev/null  # build, seeds, kept inputs replay
seeds="$build_dir/fuzz-seeds"
harnesses=("$@")
if [ ${#harnesses[@]} -eq 0 ]; then
  for b in "$build_dir"/fuzz/fuzz_*; do
    h=${b##*/fuzz_}
    [ "$h" = make_seeds ] || harnesses+=("$h")
  done
fi
echo "| harness | executions | wall s | exec/s | cov | ft | corpus |"
echo "|---|---:|---:|---:|---:|---:|---:|"
failed=0
for h in "${harnesses[@]}"; do
  dirs=()
  [ -d "tests/fuzz/corpus/$h" ] && dirs+=("tests/fuzz/corpus/$h")
  [ -d "$seeds/$h" ] && dirs+=("$seeds/$h")
  case $h in tuning_toml) dirs+=(data/tunings) ;; track_toml) dirs+=(data/tracks) ;; script) dirs+=(clients/scripts) ;; esac
  work="$build_dir/fuzz-bench/$h"
  art="$build_dir/fuzz-artifacts/$h"
  mkdir -p "$work" "$art"
  log="$build_dir/fuzz-bench/$h.log"
  start=$(date +%s.%N)
  limit=(-runs="$runs")
  [ -n "${FUZZ_BENCH_SECONDS:-}" ] && limit+=(-max_total_time="$FUZZ_BENCH_SECONDS")
  if ! nice -n 19 "$build_dir/fuzz/fuzz_$h" "${limit[@]}" -rss_limit_mb=2048 -timeout=20 -print_final_stats=1 \
      -artifact_prefix="$art/" "$work" "${dirs[@]}" >"$log" 2>&1; then
    echo "| $h | FAILED: see $log | | | | | |"
    failed=1
    continue
  fi
  end=$(date +%s.%N)
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
  read -r cov ft < <(grep -oE 'cov: [0-9]+ ft: [0-9]+' "$log" | tail -1 | awk '{print $2, $4}')
  corpus=$(grep -oE 'corp: [0-9]+' "$log" | tail -1 | awk '{print $2}')
  awk -v h="$h" -v e="$execs" -v s="$start" -v t="$end" -v c="$cov" -v f="$ft" -v n="$corpus" \
    'BEGIN { w = t - s; printf "| %s | %d | %.0f | %.0f | %d | %d | %d |\n", h, e, w, e / w, c, f, n }'
done
exit $failed
