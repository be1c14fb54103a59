#!/usr/bin/env bash
# Fails when an object file of the sim path references a libm transcendental function.
# glibc's sin/cos/atan2/... differ between CPUs (FMA or not) and architectures; the sim path
# must call det::sin etc. (sim_server/core/det_math.hpp, SLEEF) instead.
# Usage: libm_symbol_scan.sh ARCHIVE_OR_OBJECT...   (nm from binutils)
set -euo pipefail
[ $# -gt 0 ] || { echo "usage: $0 ARCHIVE_OR_OBJECT..." >&2; exit 2; }
names='sin|cos|sincos|tan|atan|atan2|asin|acos|sinh|cosh|tanh|exp|exp2|expm1|log|log2|log10|log1p|pow|cbrt|hypot'
pattern="^(__)?(${names})(f|l)?(_finite)?(@.*)?$"
found=0
for file in "$@"; do
  [ -e "$file" ] || { echo "libm scan: $file does not exist" >&2; exit 2; }
  # -A names the archive member; -u lists only the symbols the object needs from elsewhere.
  while read -r where symbol; do
    if [[ "$symbol" =~ $pattern ]]; then
      echo "libm scan: ${where%:} references libm's '$symbol' (use det:: from sim_server/core/det_math.hpp)"
      found=1
    fi
  done < <(nm -A -u "$file" 2>/dev/null | awk '{print $1, $NF}')
done
if [ "$found" -ne 0 ]; then
  exit 1
fi
echo "libm scan: no libm transcendental symbol in $# file(s): $*"
