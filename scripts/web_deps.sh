#!/usr/bin/env bash
# Installs JavaScript from the npm registry, exactly as pinned by each package-lock.json (npm ci):
# - the dashboard page's chart library (uPlot) into clients/python/src/tunesim/dashboard/web;
#   the page loads it from the dashboard itself, never from a CDN, so it works offline;
# - Foxglove's own message schemas (@foxglove/schemas) into tests/integration/mcap/foxglove, which
#   the MCAP tests check tunesim's foxglove.* channels against (dumped as JSON Schema to
#   node_modules/.foxglove-jsonschema.json).
# A no-op for a folder whose lockfile is already installed.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)

# npm_ci DIR FILE: npm ci in DIR unless its lockfile is installed and DIR/FILE exists.
npm_ci() {
  local dir=$1 file=$2 stamp want
  stamp=$dir/node_modules/.lock.sha256
  want=$(sha256sum "$dir/package-lock.json" | cut -d' ' -f1)
  if [ "$(cat "$stamp" 2>/dev/null)" = "$want" ] && [ -f "$dir/$file" ]; then
    return 0
  fi
  echo "web deps: npm ci in $dir" >&2
  (cd "$dir" && npm ci --no-audit --no-fund --loglevel=error >&2)
  echo "$want" > "$stamp"
}

npm_ci "$root/clients/python/src/tunesim/dashboard/web" node_modules/uplot/dist/uPlot.iife.min.js
foxglove=$root/tests/integration/mcap/foxglove
npm_ci "$foxglove" node_modules/@foxglove/schemas/jsonschema.js
if [ ! -s "$foxglove/node_modules/.foxglove-jsonschema.json" ] ||
   [ "$foxglove/node_modules/.lock.sha256" -nt "$foxglove/node_modules/.foxglove-jsonschema.json" ]; then
  (cd "$foxglove" && node -e '
    const s = require("@foxglove/schemas/jsonschema");
    const byName = {};
    for (const v of Object.values(s)) if (v && v.title) byName[v.title] = v;
    process.stdout.write(JSON.stringify(byName));' > node_modules/.foxglove-jsonschema.json)
fi
