#!/usr/bin/env bash
# ctest dds_python_subscriber: SOURCE_DIR BUILD_DIR. Runs state_subscriber.py with the venv's
# PyPI cyclonedds and the `idlc -l py` types; exit 77 (skipped) when ./test.sh has not made them.
set -euo pipefail
src=$1
build=$2
venv=${TUNESIM_VENV:-$build/venv}
types=$build/dds_python
if [ ! -x "$venv/bin/python" ] || [ ! -f "$types/tunesim/__init__.py" ]; then
  echo "SKIP: no $venv or $types (run scripts/python_env.sh and scripts/dds_python_types.sh)"
  exit 77
fi
exec "$venv/bin/python" "$src/tests/integration/dds/state_subscriber.py" --server "$build/bin/tunesim-server" \
  --types "$types" --config "$src/data/dds/cyclonedds-loopback.xml" --domain 48
