#!/usr/bin/env bash
# Generates Python classes of the typed DDS topics with `idlc -l py` from the build's generated
# IDL (build/sim_server/transport/tunesim_types.idl) into build/dds_python, and prints that
# directory. Usage: scripts/dds_python_types.sh [VENV] (default: the one python_env.sh makes).
#
# Where the Python backend of idlc comes from: Debian's idlc (cyclonedds-tools 0.10.2) has
# none. PyPI's cyclonedds 11.0.1 has one (cyclonedds/_idlpy*.so), but the idlc bundled in its
# wheel crashes in the dynamic loader before main (upstream cyclonedds-python issue 336), and
# Debian's idlc cannot load the 11.0.1 backend (it is built against libcycloneddsidl 11). So
# the 0.10.2 release of the same package is built from source against Debian's Cyclone 0.10.2
# into its own directory (build/idlpy-0.10.2), used only for code generation. The generated
# classes are plain Python on cyclonedds.idl, which the pinned 11.0.1 runtime reads.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=$(realpath "${TUNESIM_BUILD_DIR:-build}")
venv=${1:-$(./scripts/python_env.sh)}
idl="$build_dir/sim_server/transport/tunesim_types.idl"
backend="$build_dir/idlpy-0.10.2"
out="$build_dir/dds_python"
[ -f "$idl" ] || { echo "dds python types: $idl missing (build first)" >&2; exit 1; }
if [ ! -f "$backend/.installed" ]; then
  echo "dds python types: building the idlc Python backend (cyclonedds 0.10.2) into $backend" >&2
  lib=$(dirname "$(ls /usr/lib/*/libddsc.so | head -1)")
  home=$(mktemp -d)
  trap 'rm -rf "$home"' EXIT
  ln -s /usr/include "$home/include" && ln -s "$lib" "$home/lib" && ln -s /usr/bin "$home/bin"
  rm -rf "$backend"
  CYCLONEDDS_HOME=$home "$venv/bin/python" -m pip install --quiet --disable-pip-version-check --no-deps \
    --target "$backend" cyclonedds==0.10.2 >&2
  touch "$backend/.installed"
fi
if [ ! -f "$out/.stamp" ] || [ "$idl" -nt "$out/.stamp" ]; then
  rm -rf "$out" && mkdir -p "$out"
  (cd "$out" && PATH="$venv/bin:$PATH" PYTHONPATH="$backend" idlc -l py "$idl" >&2)
  [ -f "$out/tunesim/__init__.py" ] || { echo "dds python types: idlc -l py produced nothing" >&2; exit 1; }
  # The 0.10.2 backend writes IDL octet as types.uint8, which the 11.0.1 runtime announces as
  # XTypes TK_UINT8, a kind Cyclone 0.10 does not know: the daemon's Cyclone logs "invalid type
  # object" and crashes in its type lookup. types.byte is octet's own kind (TK_BYTE), as in the
  # daemon's type information.
  sed -i 's/types\.uint8\b/types.byte/g' "$out"/tunesim/_*.py
  touch "$out/.stamp"
fi
echo "$out"
