#!/usr/bin/env bash
# CTest group `package` (issue 21): checks the Debian package that package.build made from this
# build tree with cpack, the way a vehicle would meet it:
#   - the control fields: name, the version `sbnav --version` prints, dependencies from
#     dpkg-shlibdeps (and no Debian libfastrtps2.9 when the Release Fast DDS is bundled);
#   - the contents and the conffiles (every file under /etc);
#   - the bundled Fast DDS is found through RUNPATH, inside the package;
#   - the extracted /usr/bin/sbnav runs the paper mission from an unrelated folder, taking the
#     mission from its own /usr/share/sbnav, with the same numbers as the build tree;
#   - lintian: no errors (the warnings are printed);
#   - systemd-analyze verify on the units, and systemd-analyze security's exposure score of
#     sbnav@auv.service, which must stay below 5.0 ("OK" in systemd's words).
# A tool that is missing (lintian, systemd-analyze) skips its part with a message; exit 77
# (CTest's SKIP_RETURN_CODE) without dpkg-deb.
#
#   tests/packaging/package_check.sh BUILD_DIR SOURCE_DIR PACKAGE_DIR
set -euo pipefail
build="$(cd "$1" && pwd)"
src="$(cd "$2" && pwd)"
sbnav="$build/bin/sbnav"
fail=0
bad() { echo "FAIL: $*"; fail=1; }
for t in dpkg-deb readelf; do
  command -v "$t" >/dev/null || { echo "SKIP: $t not installed (apt install dpkg-dev cmake binutils)"; exit 77; }
done
tmp="$(mktemp -d /tmp/sbnav-package-check.XXXXXX)"
trap 'rm -rf "$tmp"' EXIT

# 1. The package.
deb="$(ls "$3"/sbnav_*.deb 2>/dev/null | head -1)"
[[ -f "$deb" ]] || { echo "FAIL: no sbnav_*.deb in $3 (package.build)"; exit 1; }
echo "package: $(basename "$deb") ($(du -h "$deb" | cut -f1))"

# 2. Control fields.
version="$("$sbnav" --version | head -1 | cut -d' ' -f2)"
[[ "$(dpkg-deb -f "$deb" Package)" == sbnav ]] || bad "Package is not sbnav"
[[ "$(dpkg-deb -f "$deb" Version)" == "$version" ]] || bad "Version $(dpkg-deb -f "$deb" Version) is not sbnav --version's $version"
[[ "$version" =~ ^[0-9]+\.[0-9]+\.[0-9]+(\+git[0-9]{8}\.[0-9a-f]{7})?$ ]] || bad "version $version is not upstream+git<date>.<hash>"
depends="$(dpkg-deb -f "$deb" Depends)"
echo "Depends: $depends"
for d in libc6 libstdc++6 adduser libyaml-cpp0.7 libgps28 libopencv-core406 libfastcdr1 libtinyxml2-9; do
  [[ ",$depends," == *", $d "* || ",$depends," == *",$d "* || ",$depends," == *" $d,"* || ",$depends," == *",$d,"* || ",$depends," == *" $d ("* || ",$depends," == *",$d ("* ]] \
    || bad "Depends lacks $d"
done

# 3. Contents and conffiles.
dpkg-deb -c "$deb" | awk '{print $6}' > "$tmp/contents"
bundled=0
if grep -q '^./usr/lib/sbnav/libfastrtps.so' "$tmp/contents"; then bundled=1; fi
if [[ $bundled == 1 && "$depends" == *libfastrtps2.9* ]]; then bad "bundles Fast DDS but depends on Debian's libfastrtps2.9"; fi
for f in ./usr/bin/sbnav ./usr/share/sbnav/qos/sbnav_qos.xml ./usr/share/sbnav/missions/paper_sim.yaml \
         ./etc/sbnav/launch/auv.yaml ./etc/sbnav/launch/asv.yaml ./etc/sbnav/params/auv_estimator.yaml \
         ./etc/default/sbnav ./lib/systemd/system/sbnav@.service ./lib/systemd/system/sbnav-bag-prune.timer \
         ./usr/lib/tmpfiles.d/sbnav.conf ./usr/share/doc/sbnav/copyright ./usr/share/doc/sbnav/changelog.gz ./usr/share/man/man1/sbnav.1.gz; do
  grep -qxF "$f" "$tmp/contents" || bad "the package lacks $f"
done
mkdir -p "$tmp/control"
dpkg-deb -e "$deb" "$tmp/control"
grep '^./etc/' "$tmp/contents" | grep -v '/$' | sed 's/^\.//' | sort > "$tmp/etc-files"
sort "$tmp/control/conffiles" > "$tmp/conffiles"
diff "$tmp/etc-files" "$tmp/conffiles" > /dev/null || { bad "conffiles differ from the files under /etc:"; diff "$tmp/etc-files" "$tmp/conffiles" || true; }
for s in postinst prerm postrm; do sh -n "$tmp/control/$s" || bad "$s: not valid sh"; done

# 4. The extracted tree: RUNPATH, the private Fast DDS, the installed launch files.
dpkg-deb -x "$deb" "$tmp/root"
runpath="$(readelf -d "$tmp/root/usr/bin/sbnav" | sed -n 's/.*(RUNPATH).*\[\(.*\)\]/\1/p')"
if [[ $bundled == 1 ]]; then
  [[ "$runpath" == '$ORIGIN/../lib/sbnav' ]] || bad "RUNPATH is '$runpath', not \$ORIGIN/../lib/sbnav"
  lib="$(readlink -f "$(ldd "$tmp/root/usr/bin/sbnav" | awk '/libfastrtps/ {print $3}')")"
  [[ "$lib" == "$tmp/root/usr/lib/sbnav/"* ]] || bad "libfastrtps resolves to $lib, not the package's copy"
fi
grep -q '/etc/sbnav/params/auv_dvl.yaml' "$tmp/root/etc/sbnav/launch/auv.yaml" || bad "installed auv.yaml does not use /etc/sbnav/params"
grep -q 'output: journal' "$tmp/root/etc/sbnav/launch/auv.yaml" || bad "installed auv.yaml processes do not log to the journal"
grep -q '/var/lib/sbnav/bags/{date}/auv/mission.mcap' "$tmp/root/etc/sbnav/params/auv_recorder.yaml" || bad "installed recorder does not write to /var/lib/sbnav/bags/{date}"
SBNAV_CONFIG_DIR="$tmp/root/etc/sbnav" "$tmp/root/usr/bin/sbnav" launch launch/auv.yaml --dry-run > "$tmp/dry.txt" 2>&1 \
  || { cat "$tmp/dry.txt"; bad "installed sbnav launch launch/auv.yaml --dry-run"; }
grep -q "/etc/sbnav/params/auv_estimator.yaml" "$tmp/dry.txt" || { cat "$tmp/dry.txt"; bad "launch/auv.yaml did not resolve to the config folder's"; }

# 5. The same numbers: the installed executable, its own mission file, an unrelated folder.
mkdir -p "$tmp/cwd"
( cd "$tmp/cwd" && "$tmp/root/usr/bin/sbnav" sim missions/paper_sim.yaml --seed 1 --out "$tmp/installed" -q ) \
  || bad "the installed sbnav sim missions/paper_sim.yaml failed"
"$sbnav" sim "$src/missions/paper_sim.yaml" --seed 1 --out "$tmp/buildtree" -q || bad "build tree sbnav sim failed"
if cmp -s "$tmp/installed/estimates.csv" "$tmp/buildtree/estimates.csv"; then
  echo "paper_sim seed 1: installed and build-tree estimates.csv identical ($(wc -l < "$tmp/buildtree/estimates.csv") lines)"
else
  bad "the installed sbnav's estimates differ from the build tree's"
fi

# 6. lintian.
if command -v lintian >/dev/null; then
  # TMPDIR: lintian leaves its mldbm-elf-* caches behind; in $tmp they go with it.
  TMPDIR="$tmp" lintian --tag-display-limit 0 --display-info "$deb" > "$tmp/lintian.txt" 2>&1 || true
  echo "lintian: $(grep -c '^E:' "$tmp/lintian.txt" || true) errors, $(grep -c '^W:' "$tmp/lintian.txt" || true) warnings, $(grep -c '^I:' "$tmp/lintian.txt" || true) infos"
  cat "$tmp/lintian.txt"
  if grep -q '^E:' "$tmp/lintian.txt"; then bad "lintian reports errors"; fi
else
  echo "SKIP: lintian not installed (apt install lintian)"
fi

# 7. systemd-analyze.
if command -v systemd-analyze >/dev/null; then
  # verify looks the ExecStart= binaries up under --root; the extracted tree has them.
  # ... and the units they depend on (sysinit.target, ...): this machine's.
  mkdir -p "$tmp/root/etc/systemd/system"
  cp -rn /lib/systemd/system/. "$tmp/root/lib/systemd/system/" 2>/dev/null || true
  for u in sbnav@auv.service sbnav-bag-prune.service sbnav-bag-prune.timer; do
    unit="$u"; file="$tmp/root/lib/systemd/system/${u/@auv/@}"
    [[ "$u" == *@auv* ]] && { cp "$file" "$tmp/$u"; file="$tmp/$u"; }
    if ! out="$(SYSTEMD_LOG_LEVEL=warning systemd-analyze verify --man=no --root="$tmp/root" "$file" 2>&1)" || [[ -n "$out" ]]; then
      echo "$out"
      bad "systemd-analyze verify $unit"
    else
      echo "systemd-analyze verify $unit: ok"
    fi
  done
  if systemd-analyze security --offline=yes --root="$tmp/root" "$tmp/sbnav@auv.service" > "$tmp/security.txt" 2>&1; then
    score="$(sed -n 's/.*Overall exposure level for .*: \([0-9.]*\).*/\1/p' "$tmp/security.txt")"
    echo "systemd-analyze security sbnav@auv.service: exposure $score"
    grep -E '^✗' "$tmp/security.txt" | head -40 || true
    awk -v s="$score" 'BEGIN { exit !(s != "" && s < 5.0) }' || bad "exposure $score is not below 5.0"
  else
    cat "$tmp/security.txt"
    echo "SKIP: systemd-analyze security --offline is not available here"
  fi
else
  echo "SKIP: systemd-analyze not installed"
fi

exit $fail
