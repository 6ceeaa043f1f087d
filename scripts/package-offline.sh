#!/usr/bin/env bash
# Collects sbnav's package and every Debian package it needs on a minimal Debian 12 into one
# folder, for a vessel without network:
#
#   scripts/package-offline.sh dist/sbnav_<version>_amd64.deb OUT_DIR
#   (on the vehicle)  cd OUT_DIR && apt-get install ./*.deb
#
# "Minimal" is what every Debian 12 install has (the packages of priority required, which
# debootstrap's minbase holds, and apt): apt resolves the dependencies against a dpkg status
# of only those (and what they depend on), and downloads what is missing from this machine's
# apt sources. The vehicle
# may have more installed; apt then skips what it has at the same version.
# Needs root (apt's download lock) and network here; scripts/package-clean-root checks the
# folder by installing it into a fresh root without network.
set -euo pipefail
[[ $# -eq 2 ]] || { sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }
deb="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
out="$2"
[[ -f "$deb" ]] || { echo "package-offline.sh: $deb: no such package" >&2; exit 2; }
mkdir -p "$out/partial"
out="$(cd "$out" && pwd)"
work="$(mktemp -d /tmp/sbnav-offline.XXXXXX)"
trap 'rm -rf "$work"' EXIT

# A dpkg status of a minimal system: this machine's installed packages of priority required,
# the essential ones and apt, with everything they depend on (installed alternatives and
# providers), so that apt sees a consistent system and resolves only what sbnav adds.
python3 - /var/lib/dpkg/status "$work/status" <<'PY'
import re, sys
stanzas = {}
for st in open(sys.argv[1], encoding="utf-8", errors="replace").read().split("\n\n"):
    f, key = {}, None
    for line in st.splitlines():
        if line[:1] in " \t" and key:
            f[key] += "\n" + line
        elif ":" in line:
            key, _, v = line.partition(":")
            f[key] = v.strip()
    if f.get("Package") and "install ok installed" in f.get("Status", ""):
        stanzas[f["Package"].split(":")[0]] = (f, st.strip())
provides = {}
for name, (f, _) in stanzas.items():
    for p in f.get("Provides", "").split(","):
        p = re.sub(r"\(.*?\)", "", p).strip()
        if p:
            provides.setdefault(p.split(":")[0], []).append(name)
def installed(dep):
    n = re.sub(r"\(.*?\)|\[.*?\]", "", dep).strip().split(":")[0]
    return [n] if n in stanzas else provides.get(n, [])
todo = [n for n, (f, _) in stanzas.items()
        if f.get("Priority") == "required" or f.get("Essential") == "yes" or n == "apt"]
keep = set()
while todo:
    n = todo.pop()
    if n in keep:
        continue
    keep.add(n)
    f = stanzas[n][0]
    for field in ("Depends", "Pre-Depends"):
        for group in filter(None, (g.strip() for g in f.get(field, "").split(","))):
            for alt in group.split("|"):
                hit = installed(alt)
                if hit:
                    todo.extend(hit)
                    break
open(sys.argv[2], "w").write("\n\n".join(stanzas[n][1] for n in sorted(keep)) + "\n")
print(f"base system: {len(keep)} packages", file=sys.stderr)
PY
apt-get -qq -o Dir::State::status="$work/status" -o Dir::Cache::archives="$out" \
  -o Debug::NoLocking=1 --download-only --no-install-recommends -y install "$deb" >/dev/null
rm -rf "$out/partial" "$out/lock"
cp "$deb" "$out/"
echo "$out: $(ls "$out"/*.deb | wc -l) packages, $(du -sh "$out" | cut -f1)"
