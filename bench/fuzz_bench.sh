#!/usr/bin/env bash
# Fuzzing bench: runs each libFuzzer harness (build-fuzz/, built by scripts/fuzz.sh) for
# FUZZ_BENCH_RUNS executions (default 10 million) at nice 19, starting from the kept corpus and
# the generated seeds, and prints a Markdown table of executions, wall time, CPU time, executions
# per CPU second and coverage (cov = covered edges, ft = features) per harness.
# Fails if a harness finds a crash (input kept in build-fuzz/fuzz-artifacts/<harness>/).
#   bench/fuzz_bench.sh [HARNESS...]
# FUZZ_BENCH_SECONDS=N also bounds each harness by time, whichever limit comes first (a busy
# machine); the table's executions then say how far each harness got.
# FUZZ_BENCH_JOBS=N runs N harnesses at once (default 1; one per core is the most useful).
# FUZZ_BENCH_TIMEOUT=S: seconds of wall time one input may take before it counts as a hang
# (default 120: a nice-19 harness on a busy shared machine can wait many seconds for the CPU).
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${FUZZ_BUILD_DIR:-build-fuzz}
runs=${FUZZ_BENCH_RUNS:-10000000}
jobs=${FUZZ_BENCH_JOBS:-1}
timeout=${FUZZ_BENCH_TIMEOUT:-120}
FUZZ_SECONDS=1 ./scripts/fuzz.sh "$@" >/dev/null  # build, seeds, kept inputs replay
seeds="$build_dir/fuzz-seeds"
harnesses=("$@")
if [ ${#harnesses[@]} -eq 0 ]; then
  for b in "$build_dir"/fuzz/fuzz_*; do
    h=${b##*/fuzz_}
    [ "$h" = make_seeds ] || harnesses+=("$h")
  done
fi
mkdir -p "$build_dir/fuzz-bench"

# bench_one HARNESS: runs it and writes its table row to fuzz-bench/HARNESS.row.
bench_one() {
  local h=$1 dirs=() work art log row start end limit
  [ -d "tests/fuzz/corpus/$h" ] && dirs+=("tests/fuzz/corpus/$h")
  [ -d "$seeds/$h" ] && dirs+=("$seeds/$h")
  case $h in
    tuning_toml) dirs+=(data/tunings) ;;
    track_toml) dirs+=(data/tracks) ;;
    manoeuvre_toml) dirs+=(data/manoeuvres) ;;
    script) dirs+=(clients/scripts) ;;
  esac
  work="$build_dir/fuzz-bench/$h"
  art="$build_dir/fuzz-artifacts/$h"
  log="$build_dir/fuzz-bench/$h.log"
  row="$build_dir/fuzz-bench/$h.row"
  mkdir -p "$work" "$art"
  limit=(-runs="$runs")
  [ -n "${FUZZ_BENCH_SECONDS:-}" ] && limit+=(-max_total_time="$FUZZ_BENCH_SECONDS")
  start=$(date +%s.%N)
  # /usr/bin/time: the harness's own CPU seconds, which a shared machine does not inflate.
  if ! nice -n 19 /usr/bin/time -f "cpu_s %U %S" -o "$log.time" "$build_dir/fuzz/fuzz_$h" "${limit[@]}" \
      -rss_limit_mb=2048 -timeout="$timeout" -print_final_stats=1 -artifact_prefix="$art/" "$work" "${dirs[@]}" \
      >"$log" 2>&1; then
    echo "| $h | FAILED: see $log | | | | | | |" > "$row"
    return 1
  fi
  end=$(date +%s.%N)
  local execs cov ft corpus cpu
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
  read -r cov ft < <(grep -oE 'cov: [0-9]+ ft: [0-9]+' "$log" | tail -1 | awk '{print $2, $4}')
  corpus=$(grep -oE 'corp: [0-9]+' "$log" | tail -1 | awk '{print $2}')
  cpu=$(awk '/^cpu_s/ {print $2 + $3}' "$log.time")
  awk -v h="$h" -v e="$execs" -v s="$start" -v t="$end" -v u="$cpu" -v c="$cov" -v f="$ft" -v n="$corpus" \
    'BEGIN { printf "| %s | %d | %.0f | %.0f | %.0f | %d | %d | %d |\n", h, e, t - s, u, e / (u > 0 ? u : 1), c, f, n }' > "$row"
}

echo "| harness | executions | wall s | CPU s | exec per CPU s | cov | ft | corpus |"
echo "|---|---:|---:|---:|---:|---:|---:|---:|"
for h in "${harnesses[@]}"; do
  while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do wait -n || true; done
  rm -f "$build_dir/fuzz-bench/$h.row"
  bench_one "$h" &
done
wait
failed=0
for h in "${harnesses[@]}"; do
  cat "$build_dir/fuzz-bench/$h.row" 2>/dev/null || { echo "| $h | FAILED: no result | | | | | | |"; failed=1; }
  grep -q FAILED "$build_dir/fuzz-bench/$h.row" 2>/dev/null && failed=1
done
exit $failed
