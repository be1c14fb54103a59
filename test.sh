#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test; exits non-zero on any failure.
set -euo pipefail
cd "$(dirname "$0")"
./scripts/deps.sh
./scripts/web_deps.sh
./scripts/build.sh
# The Python environment (pinned packages, build/venv) for the package, its tests and tools.
venv=$(./scripts/python_env.sh)
# Python classes of the typed DDS topics (idlc -l py on the generated IDL) for the DDS subscriber test.
./scripts/dds_python_types.sh "$venv" >/dev/null
# The Python package: built from this checkout into the venv (incremental: a persistent build
# directory), then its tests. --no-build-isolation uses the venv's pinned scikit-build-core and
# nanobind instead of downloading them.
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check --no-build-isolation \
  -C build-dir="$PWD/${TUNESIM_BUILD_DIR:-build}/pyext" ./clients/python
TUNESIM_BUILD_DIR="${TUNESIM_BUILD_DIR:-build}" "$venv/bin/python" -m pytest -q -p no:cacheprovider clients/python/tests
# The fuzz harnesses (clang, ASan + UBSan, build-fuzz/): every kept corpus input, then each
# harness for FUZZ_SECONDS: 12 harnesses at 8 s and about 1.5 s each of start-up and replay keep
# the whole step under 2 minutes.
FUZZ_SECONDS=${FUZZ_SECONDS:-8} ./scripts/fuzz.sh
# Determinism across CPUs and architectures: the probe built for -march=native and for aarch64
# (run under qemu) in build-cross/, checked against the golden pin and native recordings.
./tests/determinism/cross_check.sh
build_dir=${TUNESIM_BUILD_DIR:-build}
ctest --test-dir "$build_dir" --output-on-failure -j "$(nproc)" --timeout 600
