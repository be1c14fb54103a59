#!/usr/bin/env bash
# Installs the Debian 12 packages tunesim builds and runs with; a no-op when all are present.
set -euo pipefail
packages=(
  cmake ninja-build g++ pkg-config
  libeigen3-dev libcli11-dev libtomlplusplus-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  liblcm-dev liblcm-bin liblcm-java libglib2.0-dev
  cyclonedds-dev cyclonedds-tools
  libosmesa6-dev libpng-dev libssl-dev
  default-jdk-headless default-jre libjchart2d-java xvfb python3 python3-venv
  python3-dev  # scripts/dds_python_types.sh builds the idlc Python backend (a C extension)
  clang-14 libclang-rt-14-dev ccache
  gnuplot-nox libsleef-dev
  time  # bench/fuzz_bench.sh: CPU seconds per harness
  libzstd-dev chromium
)
# npm for the dashboard's uPlot (scripts/web_deps.sh); a Node.js that bundles npm already has it.
command -v npm > /dev/null || packages+=(npm)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "deps: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO=sudo
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y --no-install-recommends "${missing[@]}"
