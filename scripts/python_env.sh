#!/usr/bin/env bash
# Creates (or brings up to date) the project's Python virtual environment with the pinned
# packages of clients/python/requirements.txt, and prints its directory. Idempotent: a
# second run with unchanged requirements does nothing. TUNESIM_VENV overrides the location.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=${TUNESIM_VENV:-build/venv}
requirements=clients/python/requirements.txt
stamp="$venv/.requirements.sha256"
want=$(sha256sum "$requirements" | cut -d' ' -f1)
if [ ! -x "$venv/bin/python" ]; then
  echo "python env: creating $venv" >&2
  python3 -m venv "$venv"
fi
if [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  echo "python env: installing $requirements into $venv" >&2
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r "$requirements" >&2
  echo "$want" > "$stamp"
fi
realpath "$venv"
