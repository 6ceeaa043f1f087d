#!/usr/bin/env bash
# package.build: the Debian package of this build tree, with cpack, into PACKAGE_DIR (fresh),
# for the other `package` tests. Exit 77 without cpack's DEB tools (dpkg-dev).
#   tests/packaging/build_package.sh BUILD_DIR PACKAGE_DIR
set -euo pipefail
for t in cpack dpkg-deb dpkg-shlibdeps; do
  command -v "$t" >/dev/null || { echo "SKIP: $t not installed (apt install dpkg-dev)"; exit 77; }
done
rm -rf "$2"
mkdir -p "$2"
if ! cpack -G DEB --config "$1/CPackConfig.cmake" -B "$2" > "$2/cpack.log" 2>&1; then
  cat "$2/cpack.log"
  exit 1
fi
rm -rf "$2/_CPack_Packages"
ls -l "$2"/sbnav_*.deb
