#!/usr/bin/env bash
# Installs what is missing, builds, and runs the main job:
#   1. an offline lap of the gym circuit (tunesim-demo: lap report of the physics library);
#   2. the daemon on the host-local LCM default, driven by the scripted client through a lap,
#      a spy snapshot of the traffic, and a rendered frame of the car; then the daemon stops.
set -euo pipefail
cd "$(dirname "$0")"
./scripts/deps.sh
./scripts/web_deps.sh
./scripts/build.sh
bin=build/bin
track=data/tracks/gym.toml
tuning=data/tunings/default.toml
out=build/run
mkdir -p "$out"

echo "== 1/2 offline lap (tunesim-demo)"
"$bin/tunesim-demo" --track "$track" --tuning "$tuning"

echo
echo "== 2/2 daemon + scripted client"
"$bin/tunesim-server" --track "$track" --tuning "$tuning" --log-level warn &
server_pid=$!
stop_server() {
  if kill -0 "$server_pid" 2>/dev/null; then
    kill -TERM "$server_pid"
    wait "$server_pid" || true
  fi
}
trap stop_server EXIT
# On first start the daemon creates the authentication key that the client then finds.
key="${XDG_CONFIG_HOME:-$HOME/.config}/tunesim/key"
for _ in $(seq 100); do [ -f "$key" ] && break; sleep 0.1; done
"$bin/tunesim" status --timeout 10 > /dev/null
"$bin/tunesim" script clients/scripts/gym_lap.tsim
echo
echo "-- traffic (tunesim spy --once)"
"$bin/tunesim" spy --once
echo
"$bin/tunesim" frame -o "$out/lap.png" --camera chase --size 640x360
echo "frame of the lap saved to $(realpath "$out/lap.png")"
stop_server
trap - EXIT
echo "daemon stopped"
