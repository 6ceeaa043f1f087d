#!/usr/bin/env bash
# `output: journal` against a real journald: systemd-journald from Debian, started in a private
# mount namespace (its own /run/systemd and /run/log on tmpfs, so the machine's logging is not
# touched), with `sbnav launch` connecting each process's stream to it. Checks, with journalctl:
#   - each process's lines carry its name as SYSLOG_IDENTIFIER;
#   - a launcher whose stderr is such a stream (an inner `sbnav launch`, given $JOURNAL_STREAM
#     by the outer one) files deaths, restarts and giving up at priority 4 (warning), starts
#     at 6 (info), through its `<N>` prefixes, which journald strips from the message.
# Skips (77) without root, unshare or systemd-journald.
#
#   journal_check.sh SBNAV_BINARY
set -euo pipefail
sbnav="$1"
[[ $(id -u) -eq 0 ]] || { echo "SKIP: needs root (a mount namespace for a private journald)"; exit 77; }
journald=/lib/systemd/systemd-journald
[[ -x $journald ]] || { echo "SKIP: $journald not installed (apt install systemd)"; exit 77; }
command -v unshare >/dev/null || { echo "SKIP: unshare not installed"; exit 77; }
if [[ "${SBNAV_JOURNAL_CHECK_INNER:-}" != 1 ]]; then
  unshare --mount --propagation private true 2>/dev/null || { echo "SKIP: cannot make a mount namespace here"; exit 77; }
  SBNAV_JOURNAL_CHECK_INNER=1 exec unshare --mount --propagation private "$0" "$@"
fi

d="$(mktemp -d /tmp/sbnav-journal-check.XXXXXX)"
mkdir -p /run/systemd /run/log
mount -t tmpfs tmpfs /run/systemd
mount -t tmpfs tmpfs /run/log
"$journald" &
jpid=$!
cleanup() { kill "$jpid" 2>/dev/null || true; wait "$jpid" 2>/dev/null || true; rm -rf "$d"; }
trap cleanup EXIT
for _ in $(seq 100); do [[ -S /run/systemd/journal/stdout ]] && break; sleep 0.05; done
[[ -S /run/systemd/journal/stdout ]] || { echo "FAIL: journald did not open its stdout socket"; exit 1; }

cat > "$d/inner.yaml" <<Y
launch: inner
processes:
  - name: crash
    command: [sh, -c, 'echo crashing; exit 3']
    restart: {max_restarts: 1, backoff_s: 0.1}
    output: journal
  - name: main
    command: [sh, -c, 'sleep 2']
    role: main
    output: journal
Y
cat > "$d/outer.yaml" <<Y
launch: outer
processes:
  - name: inner
    command: [sbnav, launch, $d/inner.yaml, --shm-dir, $d]
    role: main
    restart: {max_restarts: 0}
    output: journal
Y
"$sbnav" launch "$d/outer.yaml" --shm-dir "$d" > "$d/outer.log" 2>&1 || true
sleep 0.5  # journald writes what it received
fail=0
q() { journalctl -D /run/log/journal --no-pager -o cat "$@"; }
check() {  # check DESCRIPTION EXPECTED-COUNT-MIN journalctl-args...
  local what="$1" min="$2"; shift 2
  local n; n="$(q "$@" | wc -l)"
  if (( n >= min )); then echo "ok    $what ($n)"; else echo "FAIL  $what: $n lines"; q "$@" | head; fail=1; fi
}
check "crash's own lines under its name" 2 -t crash --grep '^crashing$'
check "the inner launcher's restart at warning" 1 -t inner -p warning --grep 'crash: restart 1 of 1'
check "its death notices at warning" 2 -t inner -p warning --grep 'crash: pid [0-9]+ ended, exit 3'
check "its giving up at warning" 1 -t inner -p warning --grep 'crash gave up after 1 restart'
check "its starts at info" 2 -t inner -p info --grep 'started pid'
if q -t inner -p warning | grep -q 'started pid'; then echo "FAIL  a start filed as a warning"; fail=1; fi
if q -t inner | grep -q '^<[0-9]>'; then echo "FAIL  a <N> prefix reached the message"; fail=1; fi
(( fail == 0 )) || { echo "--- outer launcher:"; cat "$d/outer.log"; echo "--- journal:"; journalctl -D /run/log/journal --no-pager -o short; }
exit $fail
