#!/usr/bin/env bash
# After a plain `sbnav run`, each process's log in DIR/logs says what it did at info level:
# its parameters, its topics' matches, its counters and how it ended. Prints what is missing.
set -euo pipefail
logs="${1:?usage: process_logs_say_what_they_did.sh RUN_DIR}/logs"
n=0 bad=0
for f in "$logs"/*.log; do
  [[ $(basename "$f") == launch.log ]] && continue
  n=$((n + 1))
  for want in ' info ' 'configured from' ' active' 'matched' ' published' 'released'; do
    if ! grep -q -- "$want" "$f"; then
      echo "$f: no line with '$want'"
      bad=1
    fi
  done
  if grep -q ' error ' "$f"; then
    echo "$f: has errors:"; grep ' error ' "$f" | head -5
    bad=1
  fi
done
[[ $n -ge 3 ]] || { echo "only $n process logs in $logs"; exit 1; }
[[ $bad -eq 0 ]] && echo "$n process logs, each with its parameters, matches, counters and end"
exit $bad
