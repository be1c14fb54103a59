#!/usr/bin/env bash
# ctest dds_hostile_type: SOURCE_DIR BUILD_DIR. Runs hostile_type_test.py with the venv's PyPI
# cyclonedds; exit 77 (skipped) when ./test.sh has not made the venv.
set -euo pipefail
src=$1
build=$2
venv=${TUNESIM_VENV:-$build/venv}
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c "import cyclonedds" 2>/dev/null; then
  echo "SKIP: no $venv with cyclonedds (run scripts/python_env.sh)"
  exit 77
fi
exec "$venv/bin/python" "$src/tests/integration/dds/hostile_type_test.py" --server "$build/bin/tunesim-server" \
  --cli "$build/bin/tunesim" --config "$src/data/dds/cyclonedds-loopback.xml" --domain 49
