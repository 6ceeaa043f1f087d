#!/usr/bin/env bash
# Build Debian's own Fast DDS 2.9.1 source package (src:fastdds, binary
# libfastrtps2.9 / libfastrtps-dev) in CMake Release mode (-O3, NDEBUG) into a
# cache prefix outside the clone. Debian's stock libfastrtps is built without
# NDEBUG and is much slower; link this one instead:
#
#   cmake -DCMAKE_PREFIX_PATH="$(scripts/build-fastdds-release.sh --prefix-only)" ...
#
# Idempotent: a finished install leaves $PREFIX/.sbnav-build-ok; when it is
# there the script says so and exits at once. See docs/fastdds-build.md.
set -euo pipefail

FASTDDS_VERSION=2.9.1          # upstream version we expect from Debian 12
FASTDDS_SOVERSION=2.9          # soname of libfastrtps in Debian 12
SRC_PKG=fastdds                # Debian source package name
CACHE_ROOT="${SBNAV_CACHE:-/var/cache/sbnav}"
PREFIX="${SBNAV_FASTDDS_PREFIX:-$CACHE_ROOT/fastdds-$FASTDDS_VERSION-release}"
WORK="$CACHE_ROOT/build-fastdds"
STAMP="$PREFIX/.sbnav-build-ok"
LOG="$WORK/build.log"
DEBSRC_FILE=/etc/apt/sources.list.d/sbnav-deb-src.sources
BUILD_DEPS=(libasio-dev libtinyxml2-dev libfoonathan-memory-dev libssl-dev
    nlohmann-json3-dev tao-pegtl-dev libsqlite3-dev libfastcdr-dev
    libboost-dev cmake g++ make dpkg-dev)

usage() {
    cat <<EOF
Usage: $(basename "$0") [--prefix-only | --help]

Builds Debian's Fast DDS $FASTDDS_VERSION source package (apt-get source $SRC_PKG)
in Release mode and installs it into
  $PREFIX
(the cache root is \${SBNAV_CACHE:-/var/cache/sbnav}). Reuses a finished
install (stamp file .sbnav-build-ok) and exits at once. Needs root (or sudo)
the first time: it may add a deb-src entry ($DEBSRC_FILE),
run apt-get update and install missing build dependencies.

  --prefix-only   print the install prefix and exit (use it as CMAKE_PREFIX_PATH)
  --help          this text

Environment: SBNAV_CACHE (cache root), SBNAV_FASTDDS_PREFIX (override prefix),
SBNAV_FASTDDS_KEEP_WORK=1 (keep source and build trees after success).
EOF
}

case "${1:-}" in
    "") ;;
    --prefix-only) echo "$PREFIX"; exit 0 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "unknown argument: $1" >&2; usage >&2; exit 2 ;;
esac

# ---- fast path: complete install already there -----------------------------
if [[ -f "$STAMP" ]] && grep -q "^fastdds $FASTDDS_VERSION " "$STAMP" \
    && [[ -e "$PREFIX/lib/libfastrtps.so.$FASTDDS_SOVERSION" ]]; then
    echo "fastdds: reusing Release build in $PREFIX ($(head -n1 "$STAMP"))"
    exit 0
fi

say() { echo "fastdds: $*"; }
die() { echo "fastdds: ERROR: $*" >&2; exit 1; }

SUDO=()
if [[ $EUID -ne 0 ]]; then
    if command -v sudo >/dev/null 2>&1; then SUDO=(sudo); fi
fi
as_root() {
    if [[ $EUID -ne 0 && ${#SUDO[@]} -eq 0 ]]; then
        die "need root for: $*"
    fi
    "${SUDO[@]}" "$@"
}

T0=$(date +%s)
mkdir -p "$WORK"
cd "$WORK"      # never leave anything in the caller's directory (the clone)
: >"$LOG"
# Run a command with its output going to the log; on failure show the tail.
logged() {
    local what=$1; shift
    echo "=== $what: $* ($(date -u +%FT%TZ))" >>"$LOG"
    if ! "$@" >>"$LOG" 2>&1; then
        echo "fastdds: ERROR: $what failed; last lines of $LOG:" >&2
        tail -n 25 "$LOG" >&2
        echo "fastdds: full log: $LOG" >&2
        exit 1
    fi
}

APT_UPDATED=0
apt_update() {
    say "apt-get update"
    logged "apt-get update" as_root apt-get update
    APT_UPDATED=1
}

# ---- 1. deb-src entry -------------------------------------------------------
# Debian archive URIs (deb.debian.org, security.debian.org, snapshot, mirrors
# whose path ends in /debian or /debian-security).
DEBIAN_URI_RE='debian\.org/|/debian(-security)?/?$|/debian(-security)?/?[ \t]'

source_files() {
    local f
    for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list \
             /etc/apt/sources.list.d/*.sources; do
        [[ -f $f ]] && echo "$f"
    done
    return 0
}

# deb822 (*.sources). mode=detect: exit 0 if an enabled deb-src stanza for a
# Debian URI exists. mode=emit: print the enabled "deb" stanzas for Debian
# URIs again with "Types: deb-src" (other fields, incl. Signed-By, kept).
# shellcheck disable=SC2016  # awk program, not shell
DEB822_AWK='
function flush(   i) {
    if (nl > 0 && enabled != "no" && uris ~ re) {
        if (mode == "detect") {
            if (types ~ /(^|[ \t])deb-src([ \t]|$)/) found = 1
        } else if (types ~ /(^|[ \t])deb([ \t]|$)/) {
            print "# from " src
            for (i = 1; i <= nl; i++) print buf[i]
            print ""
        }
    }
    nl = 0; types = ""; uris = ""; enabled = ""; last = ""
}
FNR == 1 { flush() }
/^[ \t]*#/ { next }
/^[ \t]*$/ { flush(); next }
{
    if (nl == 0) src = FILENAME
    if ($0 ~ /^[^ \t][^:]*:/) {
        key = tolower(substr($0, 1, index($0, ":") - 1))
        val = substr($0, index($0, ":") + 1)
        last = key
        line = $0
        if (key == "types") { types = val; line = "Types: deb-src" }
        else if (key == "uris") uris = val " "
        else if (key == "enabled") {
            enabled = tolower(val); gsub(/[ \t]/, "", enabled); next
        }
    } else {
        line = $0
        if (last == "uris") uris = uris $0 " "
    }
    buf[++nl] = line
}
END { flush(); if (mode == "detect") exit(found ? 0 : 1) }'

# One-line format (sources.list, *.list): same two modes; emit writes deb822.
# shellcheck disable=SC2016
ONELINE_AWK='
/^[ \t]*(#|$)/ { next }
$1 == "deb" || $1 == "deb-src" {
    line = $0; opts = ""
    if (match(line, /\[[^]]*\]/)) {
        opts = substr(line, RSTART + 1, RLENGTH - 2)
        line = substr(line, 1, RSTART - 1) " " substr(line, RSTART + RLENGTH)
    }
    n = split(line, f, /[ \t]+/)
    k = 0
    for (i = 1; i <= n; i++) if (f[i] != "") w[++k] = f[i]
    type = w[1]; uri = w[2]; suite = w[3]; comps = ""
    for (i = 4; i <= k; i++) comps = comps (comps == "" ? "" : " ") w[i]
    if ((uri " ") !~ re) next
    if (mode == "detect") { if (type == "deb-src") found = 1; next }
    if (type != "deb") next
    signed = ""
    m = split(opts, o, /[ \t]+/)
    for (i = 1; i <= m; i++) if (o[i] ~ /^signed-by=/) signed = substr(o[i], 11)
    print "# from " FILENAME
    print "Types: deb-src"
    print "URIs: " uri
    print "Suites: " suite
    if (comps != "") print "Components: " comps
    if (signed != "") print "Signed-By: " signed
    print ""
}
END { if (mode == "detect") exit(found ? 0 : 1) }'

have_debian_deb_src() {
    local f
    while read -r f; do
        if [[ $f == *.sources ]]; then
            awk -v mode=detect -v re="$DEBIAN_URI_RE" "$DEB822_AWK" "$f" && return 0
        else
            awk -v mode=detect -v re="$DEBIAN_URI_RE" "$ONELINE_AWK" "$f" && return 0
        fi
    done < <(source_files)
    return 1
}

ensure_deb_src() {
    if have_debian_deb_src; then
        say "deb-src for the Debian archive already configured"
        # (no grep -q here: with pipefail, its early exit SIGPIPEs apt-cache)
        if ! apt-cache showsrc "$SRC_PKG" 2>/dev/null | grep "^Package: $SRC_PKG\$" >/dev/null; then
            apt_update      # configured but its Sources lists are missing/stale
        fi
        return 0
    fi
    local f gen
    gen=$(while read -r f; do
        if [[ $f == *.sources ]]; then
            awk -v mode=emit -v re="$DEBIAN_URI_RE" "$DEB822_AWK" "$f"
        else
            awk -v mode=emit -v re="$DEBIAN_URI_RE" "$ONELINE_AWK" "$f"
        fi
    done < <(source_files))
    [[ -n $gen ]] || die "no Debian 'deb' entry found in /etc/apt; cannot derive a deb-src entry"
    say "adding $DEBSRC_FILE (deb-src for the same URIs/Suites/Components)"
    printf '# Added by sbnav scripts/build-fastdds-release.sh (apt-get source %s)\n\n%s\n' \
        "$SRC_PKG" "$gen" | as_root tee "$DEBSRC_FILE" >/dev/null
    apt_update
}

# ---- 2. build dependencies ---------------------------------------------------
ensure_build_deps() {
    local p missing=()
    for p in "${BUILD_DEPS[@]}"; do
        if [[ $(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true) != "install ok installed" ]]; then
            missing+=("$p")
        fi
    done
    if [[ ${#missing[@]} -eq 0 ]]; then
        say "build dependencies already installed"
        return 0
    fi
    [[ $APT_UPDATED -eq 1 ]] || apt_update
    say "installing: ${missing[*]}"
    logged "apt-get install" as_root env DEBIAN_FRONTEND=noninteractive \
        apt-get install -y --no-install-recommends "${missing[@]}"
}

ensure_deb_src
ensure_build_deps

# ---- 3. source tree (Debian patches applied by dpkg-source for 3.0 quilt) ---
SRC_PARENT="$WORK/src"
mkdir -p "$SRC_PARENT"
# Let apt's sandbox user write the downloads (avoids the "unsandboxed" warning).
if [[ $EUID -eq 0 ]] && id _apt >/dev/null 2>&1; then chown _apt "$SRC_PARENT"; fi
rm -rf "$SRC_PARENT"/"$SRC_PKG"-*/            # a stale tree of an earlier run
say "apt-get source $SRC_PKG (into $SRC_PARENT)"
(cd "$SRC_PARENT" && logged "apt-get source" apt-get source "$SRC_PKG")
SRC_DIR=$(find "$SRC_PARENT" -mindepth 1 -maxdepth 1 -type d -name "$SRC_PKG-*" | head -n1)
[[ -n $SRC_DIR && -f $SRC_DIR/CMakeLists.txt ]] || die "no source tree in $SRC_PARENT (see $LOG)"
DEB_VERSION=$(dpkg-parsechangelog -l "$SRC_DIR/debian/changelog" -S Version)
[[ $DEB_VERSION == "$FASTDDS_VERSION"+* || $DEB_VERSION == "$FASTDDS_VERSION"-* ]] \
    || die "Debian ships $SRC_PKG $DEB_VERSION, this script expects $FASTDDS_VERSION"
say "source $SRC_PKG $DEB_VERSION in $SRC_DIR"

# ---- 4. configure, build, install -------------------------------------------
BUILD_DIR="$WORK/build"
rm -rf "$BUILD_DIR"
# Release (-O3 -DNDEBUG) instead of Debian's CMAKE_BUILD_TYPE=None (-O2, no
# NDEBUG). The rest mirrors debian/rules: SECURITY=ON, FORCE_CXX=17,
# -fvisibility-inlines-hidden; shared libs; system fastcdr/asio/tinyxml2
# (THIRDPARTY=OFF; the +ds tarball has no bundled copies, and Debian's patches
# switch Boost, sqlite3, nlohmann-json and PEGTL to the system packages);
# LIB_INSTALL_DIR=lib puts the CMake config in lib/cmake/fastrtps (Debian
# patch 0003). It must be typed (:PATH): upstream declares it as a PATH cache
# entry, and CMake turns an untyped relative -D value of a PATH entry into an
# absolute path under the *current directory* (the install then lands there,
# outside the prefix). No tools, docs, tests or examples.
CMAKE_FLAGS=(
    -DCMAKE_BUILD_TYPE=Release
    -DCMAKE_INSTALL_PREFIX="$PREFIX"
    -DLIB_INSTALL_DIR:PATH=lib
    -DBUILD_SHARED_LIBS=ON
    -DFORCE_CXX=17
    -DCMAKE_CXX_FLAGS=-fvisibility-inlines-hidden
    -DSECURITY=ON
    -DCOMPILE_TOOLS=OFF
    -DCOMPILE_EXAMPLES=OFF
    -DBUILD_DOCUMENTATION=OFF
    -DEPROSIMA_BUILD_TESTS=OFF
    -DTHIRDPARTY=OFF
    -DTHIRDPARTY_UPDATE=OFF
)
say "configure (${CMAKE_FLAGS[*]})"
logged "cmake configure" cmake -S "$SRC_DIR" -B "$BUILD_DIR" "${CMAKE_FLAGS[@]}"
say "build with -j$(nproc) (log: $LOG)"
logged "cmake build" cmake --build "$BUILD_DIR" -j"$(nproc)"
# No stamp, so whatever is in $PREFIX is a broken earlier attempt: replace it,
# but never wipe a directory that is not ours (SBNAV_FASTDDS_PREFIX typo).
if [[ -d $PREFIX && -n $(ls -A "$PREFIX") ]]; then
    [[ -d $PREFIX/include/fastrtps || -d $PREFIX/lib/cmake/fastrtps ]] \
        || die "$PREFIX is not empty and holds no Fast DDS install; not removing it"
    rm -rf "$PREFIX"
fi
say "install into $PREFIX"
logged "cmake install" cmake --install "$BUILD_DIR"

# ---- 5. check the result, write the stamp ------------------------------------
OUTSIDE=$(grep -v "^$PREFIX/" "$BUILD_DIR/install_manifest.txt" || true)
[[ -z $OUTSIDE ]] || die "files installed outside $PREFIX: $(echo "$OUTSIDE" | head -n3 | tr '\n' ' ')"
LIB="$PREFIX/lib/libfastrtps.so.$FASTDDS_SOVERSION"
[[ -e $LIB ]] || die "$LIB missing after install"
SONAME=$(objdump -p "$LIB" | awk '$1 == "SONAME" { print $2 }')
[[ $SONAME == "libfastrtps.so.$FASTDDS_SOVERSION" ]] || die "unexpected SONAME '$SONAME' of $LIB"
CONFIG=$(find "$PREFIX" -name fastrtps-config.cmake -print -quit)
[[ -n $CONFIG ]] || die "no fastrtps-config.cmake under $PREFIX"

T1=$(date +%s)
printf 'fastdds %s (Debian source %s) Release\nbuilt %s in %ss\ncmake %s\n' \
    "$FASTDDS_VERSION" "$DEB_VERSION" "$(date -u +%FT%TZ)" "$((T1 - T0))" \
    "${CMAKE_FLAGS[*]}" >"$STAMP"

if [[ ${SBNAV_FASTDDS_KEEP_WORK:-0} != 1 ]]; then
    rm -rf "$BUILD_DIR" "$SRC_DIR"    # keeps the downloaded tarballs and the log
fi
say "done in $((T1 - T0))s: $SONAME, $(du -sh "$PREFIX" | cut -f1) in $PREFIX"
say "config: $CONFIG"
say "use: cmake -DCMAKE_PREFIX_PATH=$PREFIX ..."
