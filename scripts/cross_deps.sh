#!/usr/bin/env bash
# Installs what the cross-architecture determinism check needs (tests/determinism/cross_check.sh):
# the aarch64 cross compiler, qemu-user, and the arm64 libraries the determinism probe links.
# A no-op when all are present; apt-get update runs only when something is missing.
set -euo pipefail
packages=(g++-aarch64-linux-gnu qemu-user libsleef-dev:arm64 libtomlplusplus-dev:arm64 zlib1g-dev:arm64)
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO=sudo
if ! dpkg --print-foreign-architectures | grep -qx arm64; then
  echo "cross deps: adding the arm64 architecture"
  $SUDO dpkg --add-architecture arm64
fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "cross deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y --no-install-recommends "${missing[@]}"
