#!/usr/bin/env bash
# Runs one libFuzzer target for a while, starting from its checked-in corpus.
#
#   scripts/fuzz.sh --list              the fuzz targets
#   scripts/fuzz.sh NAME [SECONDS] [-- libFuzzer options]
#
# Builds the tree with clang and -DSBNAV_FUZZ=ON in build-fuzz/ (ASan + UBSan + libFuzzer),
# then runs build-fuzz/bin/sbnav_fuzz_NAME on a scratch copy of the corpus (new inputs found
# are left in build-fuzz/corpus/NAME; copy the interesting ones into the repository).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bdir="$here/build-fuzz"
fastdds_prefix="$("$here/scripts/build-fastdds-release.sh" --prefix-only 2>/dev/null || true)"
configure() {
  CC=clang CXX=clang++ cmake -S "$here" -B "$bdir" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DSBNAV_FUZZ=ON -DSBNAV_BUILD_TESTS=OFF -DSBNAV_FASTDDS_PREFIX="$fastdds_prefix" >/dev/null
}
if [[ "${1:-}" == "--list" ]]; then
  configure
  cut -d= -f1 "$bdir/fuzzers.txt"
  exit 0
fi
name="${1:?usage: scripts/fuzz.sh NAME [SECONDS] [-- libFuzzer options]}"
seconds="${2:-60}"
shift $(( $# >= 2 ? 2 : 1 ))
[[ "${1:-}" == "--" ]] && shift
configure
cmake --build "$bdir" -j "${SBNAV_JOBS:-$(nproc)}" --target "sbnav_fuzz_$name"
corpus_src="$(sed -n "s/^$name=//p" "$bdir/fuzzers.txt")"
[[ -n "$corpus_src" ]] || { echo "fuzz.sh: no fuzz target $name (try --list)" >&2; exit 2; }
mkdir -p "$bdir/corpus/$name"
cp -n "$corpus_src"/* "$bdir/corpus/$name"/ 2>/dev/null || true
"$bdir/bin/sbnav_fuzz_$name" -max_total_time="$seconds" -print_final_stats=1 "$@" \
  "$bdir/corpus/$name"
