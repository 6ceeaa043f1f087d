#!/usr/bin/env bash
# tests/support/shm_guard.sh on a scratch folder instead of /dev/shm: it fails a test that leaves
# a Fast DDS file and names it, passes one that cleans up, leaves alone a file a live process
# still has open (a concurrent test's), and keeps the test's own failure status.
set -u
guard="$1/tests/support/shm_guard.sh"
dir=$(mktemp -d)
holder=
trap '[[ -n "$holder" ]] && kill "$holder" 2>/dev/null; rm -rf "$dir"' EXIT
export SBNAV_SHM_GUARD_DIR="$dir" SBNAV_SHM_GUARD_LOG="$dir/log"
fail() { echo "FAIL: $*"; exit 1; }

out=$("$guard" /bin/sh -c "touch $dir/fastrtps_port7413; touch $dir/other" --gtest_filter=Suite.leaves 2>&1)
rc=$?
[[ $rc == 1 ]] || fail "a leftover gave status $rc"
[[ "$out" == *"test Suite.leaves left 1 shared-memory file(s)"*"fastrtps_port7413"* ]] || fail "not named: $out"
grep -qx "Suite.leaves fastrtps_port7413" "$dir/log" || fail "no log line: $(cat "$dir/log")"
rm -f "$dir/fastrtps_port7413" "$dir/other"

"$guard" /bin/sh -c "touch $dir/fastrtps_a; rm $dir/fastrtps_a" --gtest_filter=Suite.cleans || fail "a clean test failed"

# A file created during the test but still open in a live process: not this test's leftover.
"$guard" /bin/sh -c "touch $dir/sem.fastrtps_b; sleep 30 3<$dir/sem.fastrtps_b & echo \$! > $dir/holder" \
  --gtest_filter=Suite.concurrent || fail "a file held open was reported"
holder=$(cat "$dir/holder")
kill "$holder"

"$guard" /bin/sh -c "exit 3"
rc=$?
[[ $rc == 3 ]] || fail "the test's status 3 became $rc"
SBNAV_SHM_GUARD=0 "$guard" /bin/sh -c "touch $dir/fastrtps_c" || fail "SBNAV_SHM_GUARD=0 still checked"
echo "shm_guard: ok"
