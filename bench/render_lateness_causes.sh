#!/usr/bin/env bash
# What makes the sim thread late, with and without frames, in the same minute: runs
# tunesim-render-e2e-bench (640x360 PNG at FPS) and records the scheduler for SECONDS in its
# no-frames phase and SECONDS while frames stream (perf: sched_switch / sched_waking system-wide,
# the system calls and page faults of the server and of its renderer process), then bench/sim_thread_holders.py names, per second,
# what ran instead of the sim thread whenever it waited longer than 0.5 ms to run.
# Needs perf and tracefs (root). Run it inside a private network namespace.
# Usage: bench/render_lateness_causes.sh [BIN_DIR (build/bin)] [SECONDS (6)] [FPS (30)] [-- extra bench args]
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build/bin}
secs=${2:-6}
fps=${3:-30}
shift $(( $# < 3 ? $# : 3 ))
[ "${1:-}" = "--" ] && shift
out=$(mktemp -d /tmp/render-lateness-causes.XXXXXX)
"$bin/tunesim-render-e2e-bench" --size 640x360 --idle-seconds $((secs + 3)) --seconds $((secs + 3)) --fps "$fps" "$@" \
  >"$out/bench.txt" 2>&1 &
bench=$!
server=
for _ in $(seq 100); do
  server=$(pgrep -P "$bench" || true)
  [ -n "$server" ] && [ -d "/proc/$server/task" ] && break
  sleep 0.1
done
[ -n "$server" ] || { echo "no server started" >&2; exit 1; }
sleep 1.5
utime() { awk '{print $14}' "/proc/${2:-$server}/task/$1/stat" 2>/dev/null || echo 0; }
# The sim thread: named tunesim-sim, else (older servers) the busiest thread other than the main one.
sim=$(grep -l tunesim-sim /proc/$server/task/*/comm | head -1 | cut -d/ -f5)
[ -n "$sim" ] || sim=$(for t in /proc/$server/task/*; do t=${t##*/}; [ "$t" = "$server" ] || echo "$(utime "$t") $t"; done | sort -rn | head -1 | cut -d' ' -f2)
# The PNG thread: in the renderer process (a child of the server, tunesim-renderer) or, with
# --render-process false or an older server, in the server itself.
renderer=
for _ in $(seq 100); do
  renderer=$(pgrep -P "$server" tunesim-rendere || true)
  [ -n "$renderer" ] && break
  grep -qs tunesim-png /proc/$server/task/*/comm && break
  sleep 0.1
done
png_proc=${renderer:-$server}
png=$(grep -l tunesim-png /proc/$png_proc/task/*/comm | head -1 | cut -d/ -f5)
echo "server $server, sim thread $sim ($(cat /proc/$server/task/$sim/comm)), renderer process ${renderer:-none}, PNG thread $png"
for p in $server $renderer; do
  for t in /proc/$p/task/*; do printf '  %s %s %-16s policy %s\n' "$p" "${t##*/}" "$(cat "$t/comm")" "$(awk '{print $41}' "$t/stat")"; done
done
record() {  # $1 = label
  perf record -q -m 4096 -a -e sched:sched_switch,sched:sched_waking -o "$out/$1.sched.data" -- sleep "$secs" 2>/dev/null &
  local a=$!
  perf record -q -m 4096 -e raw_syscalls:sys_enter,raw_syscalls:sys_exit,exceptions:page_fault_user -p "$server${renderer:+,$renderer}" \
    -o "$out/$1.sys.data" -- sleep "$secs" 2>/dev/null &
  local b=$!
  wait $a $b || true
  perf script -i "$out/$1.sched.data" -F comm,tid,cpu,time,event,trace >"$out/$1.sched.txt" 2>"$out/$1.sched.err"
  grep -i lost "$out/$1.sched.err" || true
  perf script -i "$out/$1.sys.data" -F comm,tid,cpu,time,event,trace >"$out/$1.sys.txt" 2>/dev/null
  echo "== $1 (load $(cut -d' ' -f1-3 /proc/loadavg))"
  python3 bench/sim_thread_holders.py --sim-tid "$sim" --sched "$out/$1.sched.txt" --syscalls "$out/$1.sys.txt"
}
record no-frames
p0=$(utime "$png" "$png_proc")
while [ "$(utime "$png" "$png_proc")" = "$p0" ]; do sleep 0.1; done  # the first frame is encoded
sleep 1
record frames
wait $bench || true
grep -E "baseline|fps" "$out/bench.txt" || cat "$out/bench.txt"
echo "(recordings in $out)"
