#!/usr/bin/env bash
# CTest driver of bag.official_reader.*: installs the pinned npm packages into WORKDIR
# (npm ci from package-lock.json, once), writes a CDR bag with sbnav's writer and checks it
# with Foxglove's official reader. Exit 77 (skip) without node >= 20 / npm or registry.
#
#   ctest_check.sh WRITER WORKDIR COMPRESSION
#   ctest_check.sh --bag BAG WORKDIR          check an existing bag (a recorded mission)
set -euo pipefail
bag=""
if [[ "$1" == "--bag" ]]; then
  bag="$2" work="$3"
else
  writer="$1" work="$2" compression="$3"
fi
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
# shellcheck source=../npm-checks.sh
source "$here/../npm-checks.sh"
npm_check_setup "$here" "$work" mcap-check.mjs
if [[ -n "$bag" ]]; then
  node "$work/mcap-check.mjs" "$bag" > "$work/$(basename "$bag").check.json"
  node -e 'const j = JSON.parse(require("fs").readFileSync(process.argv[1])); console.log(`official reader: ${j.messages} messages, ${Object.keys(j.topics).length} topics, all decoded`)' "$work/$(basename "$bag").check.json"
  exit 0
fi
"$writer" "$work/bag_$compression.mcap" "$work/expected_$compression.json" "$compression"
node "$work/mcap-check.mjs" "$work/bag_$compression.mcap" --expect "$work/expected_$compression.json"
