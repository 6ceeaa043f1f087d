#!/usr/bin/env bash
# Fails when a source file outside the DDS runtime includes a Fast DDS header directly
# (docs/architecture.md: Fast DDS lives in components/runtime/dds only). Tests are exempt, and
# so is the generated code, which lives in the build tree. Prints every offending line.
set -euo pipefail
cd "${1:?usage: no_dds_outside_runtime.sh SOURCE_DIR}"
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  files=$(git ls-files -- '*.c' '*.cc' '*.cpp' '*.cxx' '*.h' '*.hh' '*.hpp' '*.ipp')
else
  files=$(find . -path ./.git -prune -o -path './build*' -prune -o -type f \
    \( -name '*.c' -o -name '*.cc' -o -name '*.cpp' -o -name '*.cxx' -o -name '*.h' \
       -o -name '*.hh' -o -name '*.hpp' -o -name '*.ipp' \) -print | sed 's#^\./##')
fi
bad=$(printf '%s\n' "$files" | grep -v -E '^(tests|components/runtime/dds)/' |
  { xargs -r grep -H -n -E '^[[:space:]]*#[[:space:]]*include[[:space:]]*[<"](fastdds|fastrtps)/' || true; })
if [[ -n $bad ]]; then
  echo "Fast DDS headers included outside components/runtime/dds:"
  echo "$bad"
  exit 1
fi
echo "no Fast DDS include outside components/runtime/dds ($(printf '%s\n' "$files" | wc -l) files checked)"
