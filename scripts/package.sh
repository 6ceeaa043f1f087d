#!/usr/bin/env bash
# Builds sbnav (scripts/setup.sh) and its Debian package.
#
#   scripts/package.sh [--build-dir D] [--out DIR]      -> DIR/sbnav_<version>_amd64.deb
#
# The same as `cmake --build build --target package` (which writes build/packages/), with the
# output folder of your choice. Then, on a vehicle: `apt install ./sbnav_*.deb`; without
# network, scripts/package-offline.sh collects the dependencies too.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$here/build"
out="$here/dist"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build-dir) build="$2"; shift ;;
    --out) out="$2"; shift ;;
    -h|--help) sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "package.sh: unknown option $1 (try --help)" >&2; exit 2 ;;
  esac
  shift
done
"$here/scripts/setup.sh" --build-dir "$build"
mkdir -p "$out"
cpack -G DEB --config "$build/CPackConfig.cmake" -B "$out" >/dev/null
rm -rf "$out/_CPack_Packages"
ls -1 "$out"/sbnav_*.deb
