#!/usr/bin/env bash
# Installs what sbnav needs from Debian 12's packages (only what is missing), then configures
# and builds it in ./build. Used by the README's quick start and by .ci/run.
#
#   scripts/setup.sh               install missing packages, configure, build
#   scripts/setup.sh --deps-only   install missing packages (and the Fast DDS build) only
#   scripts/setup.sh --build-dir D build in D instead of ./build
#   scripts/setup.sh --stock-fastdds  use Debian's stock libfastrtps (no Release rebuild)
#
# Fast DDS: by default Debian's own fastdds 2.9.1 source package is rebuilt in Release once
# (about 10 minutes on 2 cores) into /var/cache/sbnav by scripts/build-fastdds-release.sh and
# reused afterwards; the stock package is built without NDEBUG and is ~100x slower.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="$here/build"
deps_only=0
fastdds=release
while [[ $# -gt 0 ]]; do
  case "$1" in
    --deps-only) deps_only=1 ;;
    --build-dir) build_dir="$2"; shift ;;
    --stock-fastdds) fastdds=stock ;;
    -h|--help) sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "setup.sh: unknown option $1 (try --help)" >&2; exit 2 ;;
  esac
  shift
done

packages=(
  build-essential cmake pkg-config
  libeigen3-dev libboost-dev libboost-program-options-dev libopencv-dev
  libyaml-cpp-dev nlohmann-json3-dev libspdlog-dev libgeographiclib-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  fastddsgen libfastcdr-dev libssl-dev libtinyxml2-dev libasio-dev libfoonathan-memory-dev
  libzstd-dev liblz4-dev openssl iproute2 fastdds-tools
  clang libclang-rt-14-dev
  gpsd gpsd-clients libgps-dev
  # sd_notify and journald streams of `sbnav launch` under systemd
  libsystemd-dev
  # the package tests (ctest -L package): lintian, systemd-analyze, a clean Debian root
  lintian systemd mmdebstrap systemd-container
  # the single-node Slurm cluster of ctest -L slurm (sharded studies)
  slurm-wlm munge
)
[[ $fastdds == stock ]] && packages+=(libfastrtps-dev)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [[ ${#missing[@]} -gt 0 ]]; then
  echo "setup: installing ${missing[*]}"
  sudo_cmd=()
  [[ $(id -u) -ne 0 ]] && sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends \
    "${missing[@]}" >/dev/null
else
  echo "setup: all Debian packages present"
fi
fastdds_prefix=""
if [[ $fastdds == release ]]; then
  "$here/scripts/build-fastdds-release.sh"
  fastdds_prefix="$("$here/scripts/build-fastdds-release.sh" --prefix-only)"
fi
[[ $deps_only -eq 1 ]] && exit 0

jobs="$(nproc 2>/dev/null || echo 2)"
cmake -S "$here" -B "$build_dir" -DCMAKE_BUILD_TYPE=Release \
  -DSBNAV_FASTDDS_PREFIX="$fastdds_prefix" >/dev/null
cmake --build "$build_dir" -j "$jobs"
echo "setup: built $build_dir/bin/sbnav"
