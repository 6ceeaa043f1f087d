#!/usr/bin/env bash
# Checks the layout convention of docs/architecture.md ("Layout") over the tree: every library's
# public headers sit under include/sbnav/<path>/ and every namespace a folder declares starts
# with sbnav::<path>, where <path> is the folder's path without components/ and without a last
# core/ or component/. common/ is the one documented exception (sbnav, sbnav::yaml, sbnav::log
# under sbnav/common/). Prints every offence.
set -euo pipefail
cd "${1:?usage: layout_convention.sh SOURCE_DIR}"
bad=0
expected_path() {  # folder -> <path>
  local p="$1"
  p="${p#components/}"
  p="${p%/core}"
  p="${p%/component}"
  echo "$p"
}
# 1. include prefixes
while IFS= read -r inc; do
  lib="${inc%/include/sbnav}"
  want="$(expected_path "$lib")"
  for top in "$inc"/*; do
    [[ -d $top ]] || { echo "$top: a header directly under include/sbnav/"; bad=1; continue; }
    got="${top#"$inc"/}"
    # the prefix must be sbnav/<path>/: walk down the expected components
    if [[ ! -d "$inc/$want" ]]; then
      echo "$lib: headers under include/sbnav/$got/, expected include/sbnav/$want/"; bad=1
    elif [[ $(find "$inc" -name '*.hpp' -not -path "$inc/$want/*" | head -1) ]]; then
      echo "$lib: headers outside include/sbnav/$want/:"; find "$inc" -name '*.hpp' -not -path "$inc/$want/*"; bad=1
    fi
    break
  done
done < <(git ls-files '*/include/sbnav/*' | sed -n 's#^\(.*/include/sbnav\)/.*#\1#p' | sort -u)
# 2. namespaces
while IFS= read -r f; do
  dir="$(dirname "$f")"
  # the library folder: the part before /include/, /src/ or a component folder
  case "$dir" in
    */include/*) lib="${dir%%/include/*}" ;;
    */include) lib="${dir%/include}" ;;
    */src/*) lib="${dir%%/src/*}" ;;
    */src) lib="${dir%/src}" ;;
    *) lib="$dir" ;;
  esac
  case "$lib" in common|common/*|tests|tests/*|fuzz|fuzz/*|tools|tools/*|*/fuzz|*/tools) continue ;; esac
  want="sbnav::$(expected_path "$lib" | sed 's#/#::#g')"
  while IFS= read -r ns; do
    [[ $ns == "$want" || $ns == "$want"::* ]] && continue
    echo "$f: namespace $ns, expected $want"; bad=1
  # (a forward declaration of another library's class, `namespace X {` + `class Y;`, is no
  # namespace of this folder)
  done < <(awk '/^namespace sbnav[a-z_:0-9]* \{/ { ns = $2; getline nxt;
                 if (nxt !~ /^(class|struct) [A-Za-z_0-9]+;$/) print ns }' "$f")
done < <(git ls-files '*.cpp' '*.hpp' | grep -v -E '^(tests|tools|fuzz)/')
if [[ $bad -ne 0 ]]; then
  echo "layout convention broken (docs/architecture.md, Layout)"
  exit 1
fi
echo "layout convention holds"
