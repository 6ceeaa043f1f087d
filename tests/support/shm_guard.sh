#!/usr/bin/env bash
# Runs one test command and fails, naming the test, when it leaves a Fast DDS shared-memory file
# in /dev/shm (fastrtps_*, sem.fastrtps_*): a segment, port or lock nobody holds any more, which
# only a participant that was not deleted or a process killed with SIGKILL leaves behind.
#
# tests/CMakeLists.txt makes it the CROSSCOMPILING_EMULATOR of every test executable, so CTest
# runs each test through it: `shm_guard.sh EXE --gtest_filter=Suite.name ...`. Listing runs
# (--gtest_list_tests) and SBNAV_SHM_GUARD=0 go straight through.
#
# Under `ctest -j2` two tests share /dev/shm: a file counts as left by this test only if it was
# not there before the test, is still there after it, and no process has it open or mapped (a
# concurrent test's live segment is both). For a certain answer run each test in a private
# /dev/shm (a mount namespace).
set -u
dir=${SBNAV_SHM_GUARD_DIR:-/dev/shm}
if [[ "${SBNAV_SHM_GUARD:-1}" == 0 || " $* " == *" --gtest_list_tests "* || ! -d "$dir" ]]; then
  exec "$@"
fi
name=$(basename "$1")
for a in "$@"; do
  case "$a" in --gtest_filter=*) name="${a#--gtest_filter=}" ;; esac
done

list() { find "$dir" -maxdepth 1 \( -name 'fastrtps_*' -o -name 'sem.fastrtps_*' \) -printf '%f\n' 2>/dev/null | sort; }

# Every file of $dir that some process has open (an fd) or mapped, one pass over /proc.
in_use_list() {
  {
    # cat, not awk on the files: a process that ends meanwhile takes its maps with it, and
    # mawk stops at the first file it cannot open.
    cat /proc/[0-9]*/maps 2>/dev/null |
      awk -v d="$dir/" 'index($0, d) { print substr($0, index($0, d) + length(d)) }'
    find /proc/[0-9]*/fd -maxdepth 1 -lname "$dir/*" -printf '%l\n' 2>/dev/null | sed "s|^$dir/||"
  } | sed 's/ (deleted)$//' | sort -u |
    # A segment's named mutex (sem.<segment>_mutex) is open only while locked: in use with it.
    awk '{ print; print "sem." $0 "_mutex" }' | sort -u
}

before=$(list)
"$@"
rc=$?
after=$(list)
fresh=$(comm -13 <(printf '%s\n' "$before") <(printf '%s\n' "$after") | sed '/^$/d')
# Unused new files, looked at twice: a concurrent test that is ending closes its files a little
# before it removes them, so only what is still there and unused a moment later counts.
unused() { comm -23 <(printf '%s\n' "$1") <(in_use_list) | sed '/^$/d'; }
left=()
if [[ -n "$fresh" ]]; then
  candidates=$(unused "$fresh")
  if [[ -n "$candidates" ]]; then
    sleep "${SBNAV_SHM_GUARD_SETTLE_S:-2}"
    candidates=$(comm -12 <(printf '%s\n' "$candidates") <(list))
    [[ -n "$candidates" ]] && while IFS= read -r f; do left+=("$f"); done < <(unused "$candidates")
  fi
fi

if ((${#left[@]} > 0)); then
  echo "shm_guard: test $name left ${#left[@]} shared-memory file(s) in $dir: ${left[*]}" >&2
  # A record for a whole run (.ci/run, scripts that run the DDS tests one by one).
  if [[ -n "${SBNAV_SHM_GUARD_LOG:-}" ]]; then
    echo "$name ${left[*]}" >>"$SBNAV_SHM_GUARD_LOG"
  fi
  ((rc == 0)) && rc=1
fi
exit "$rc"
