#!/usr/bin/env bash
# Installs the dashboard page's JavaScript library (uPlot) from the npm registry, exactly as
# pinned by package-lock.json (npm ci), into clients/python/src/tunesim/dashboard/web/node_modules.
# A no-op when that lockfile is already installed. The page loads it from the dashboard itself,
# never from a CDN, so it works offline.
set -euo pipefail
cd "$(dirname "$0")/../clients/python/src/tunesim/dashboard/web"
stamp=node_modules/.lock.sha256
want=$(sha256sum package-lock.json | cut -d' ' -f1)
if [ "$(cat "$stamp" 2>/dev/null)" = "$want" ] && [ -f node_modules/uplot/dist/uPlot.iife.min.js ]; then
  exit 0
fi
echo "web deps: npm ci in $PWD" >&2
npm ci --no-audit --no-fund --loglevel=error >&2
echo "$want" > "$stamp"
