#!/usr/bin/env bash
# Installs what is missing, builds, and runs the main job: a driven lap of the gym circuit.
set -euo pipefail
cd "$(dirname "$0")"
./scripts/deps.sh
./scripts/build.sh
exec build/bin/tunesim-demo --track data/tracks/gym.toml --tuning data/tunings/default.toml "$@"
