#!/usr/bin/env bash
# Tick lateness while 640x360 PNG frames stream at 30 fps (default scheduling), for two servers run
# alternately so both see the same machine load: A = BASE_BIN_DIR/tunesim-server (e.g. a copy of
# build/bin from the previous revision), B = NEW_BIN_DIR/tunesim-server, both driven by the same
# client, NEW_BIN_DIR/tunesim-render-e2e-bench. Prints each run (with the share of late ticks in the
# bench's no-frames phase just before: what the machine's load alone costs) and the medians of the
# run-wide share of ticks later than 0.5 ms.
# A_ARGS / B_ARGS (environment): extra server arguments for each side, e.g. the same binary with
# and without the sim thread's short slice: B_ARGS="--sim-slice-us 0" bench/render_lateness_ab.sh build/bin build/bin
# Run it inside a private network namespace when other LCM traffic is around.
# Usage: bench/render_lateness_ab.sh BASE_BIN_DIR [NEW_BIN_DIR (build/bin)] [ROUNDS (3)] [SECONDS (15)] [FPS (30)]
set -euo pipefail
cd "$(dirname "$0")/.."
base=${1:?usage: $0 BASE_BIN_DIR [NEW_BIN_DIR] [ROUNDS] [SECONDS] [FPS]}
new=${2:-build/bin}
rounds=${3:-3}
seconds=${4:-15}
fps=${5:-30}
field() { python3 -c "import json,sys; j=json.load(sys.stdin); print(eval('j' + sys.argv[1]))" "$1"; }
declare -A late fps_got idle_late
for r in $(seq "$rounds"); do
  for v in A B; do
    dir=$base
    extra=${A_ARGS:-}
    [ "$v" = B ] && dir=$new && extra=${B_ARGS:-}
    server_args=()
    for a in $extra; do server_args+=("--server-arg=$a"); done
    out=$("$new/tunesim-render-e2e-bench" --server "$dir/tunesim-server" --size 640x360 --idle-seconds 5 \
      --seconds "$seconds" --fps "$fps" --json "${server_args[@]}")
    l=$(field "['results'][0]['tick_lateness_run_fraction_over_0_5ms']*100" <<<"$out")
    f=$(field "['results'][0]['fps']" <<<"$out")
    i=$(field "['idle']['tick_lateness_run_fraction_over_0_5ms']*100" <<<"$out")
    load=$(cut -d' ' -f1 /proc/loadavg)
    late[$v]+="$l "
    fps_got[$v]+="$f "
    idle_late[$v]+="$i "
    printf 'round %d %s: %6.2f %% of ticks later than 0.5 ms, %5.1f fps; no frames: %6.2f %%; load %s\n' \
      "$r" "$v" "$l" "$f" "$i" "$load"
  done
done
median() { tr ' ' '\n' | grep -v '^$' | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
for v in A B; do
  printf 'median %s: %6.2f %% of ticks later than 0.5 ms, %5.1f fps; no frames: %6.2f %% (%d runs of %s s at %s fps asked)\n' \
    "$v" "$(median <<<"${late[$v]}")" "$(median <<<"${fps_got[$v]}")" "$(median <<<"${idle_late[$v]}")" "$rounds" \
    "$seconds" "$fps"
done
