# Sourced by the CTest drivers of the checks that run Foxglove's official npm packages
# (tools/mcap-check, tools/foxglove-check): one way to install them and to skip without them.
#
#   npm_check_setup HERE WORK SCRIPT
# Exits 77 (CTest's skip) without node >= 20 / npm, or when `npm ci` fails (no registry).
# Otherwise installs HERE's pinned package.json / package-lock.json into WORK (npm ci, once per
# lock file, serialised by WORK/.lock between concurrent tests) and copies HERE/SCRIPT there.
npm_check_setup() {
  local here="$1" work="$2" script="$3"
  if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
    echo "SKIP: node or npm not found"; exit 77
  fi
  local major
  major="$(node -p 'process.versions.node.split(".")[0]')"
  if (( major < 20 )); then echo "SKIP: node $(node --version) is older than 20"; exit 77; fi
  mkdir -p "$work"
  (
    flock 9
    if ! cmp -s "$here/package-lock.json" "$work/package-lock.json" || [[ ! -d "$work/node_modules" ]]; then
      cp "$here/package.json" "$here/package-lock.json" "$work/"
      if ! (cd "$work" && timeout 600 npm ci --no-audit --no-fund --prefer-offline >npm-ci.log 2>&1); then
        tail -5 "$work/npm-ci.log"
        rm -f "$work/package-lock.json"
        echo "SKIP: npm ci failed (registry unreachable?), see $work/npm-ci.log"; exit 77
      fi
    fi
    cp "$here/$script" "$work/"
  ) 9>"$work/.lock"
}
