#!/usr/bin/env bash
# scripts/slurm-sweep against a fake sbatch (tests/scripts/fake-sbatch): the array and the
# dependent merge give the sweep.json of an unsharded run; a shard that fails once is resubmitted
# once (that shard only) and the study still completes; a shard that keeps failing makes the
# merge job fail naming it; a bad grid or --shards is refused before anything is submitted.
#
#   slurm_sweep_test.sh SOURCE_DIR SBNAV
set -euo pipefail
src="$1" sbnav="$2"
work="$(mktemp -d /tmp/sbnav-slurm-test.XXXXXX)"
trap 'rm -rf "$work"' EXIT
export SBATCH="$src/tests/scripts/fake-sbatch"
mission="$src/missions/novik_bay_2014.yaml"
study=(-- "$mission" --runs 4 --grid beacons.asv1.adaptive.radius_m=30,60,120)
fail() { echo "FAIL: $*" >&2; exit 1; }
no_wall() { sed -E 's/^  "wall_s": [^,]*/  "wall_s": 0/' "$1"; }

"$sbnav" sweep "${study[@]:1}" -q --out "$work/whole" >/dev/null
no_wall "$work/whole/sweep.json" >"$work/expected.json"

# 1. Shard 2 of 3 fails once: resubmitted alone, then merged.
export FAKE_SBATCH_DIR="$work/fake1"
mkdir -p "$FAKE_SBATCH_DIR"
FAKE_SBATCH_FAIL=2 "$src/scripts/slurm-sweep" --shards 3 --out "$work/s1" --sbnav "$sbnav" "${study[@]}" >"$work/s1.log" 2>&1 ||
  { cat "$work/s1.log"; fail "slurm-sweep exited $?"; }
cat "$FAKE_SBATCH_DIR/calls"
grep -q "array=1-3 dependency= script=shard.sh" "$FAKE_SBATCH_DIR/calls" || fail "no array of 3 tasks"
grep -Eq "array= dependency=afterany:[0-9]+ script=merge.sh args=0" "$FAKE_SBATCH_DIR/calls" || fail "no merge job after the array"
[[ "$(grep -c "script=shard.sh" "$FAKE_SBATCH_DIR/calls")" == 2 ]] || fail "shards not resubmitted exactly once"
grep -q "array=2 dependency= script=shard.sh" "$FAKE_SBATCH_DIR/calls" || fail "the retry is not shard 2 alone"
grep -Eq "dependency=afterany:[0-9]+ script=merge.sh args=1" "$FAKE_SBATCH_DIR/calls" || fail "no merge job after the retry"
[[ -f "$work/s1/sweep.json" ]] || { cat "$work/s1/logs/"*; fail "no sweep.json"; }
no_wall "$work/s1/sweep.json" | cmp -s - "$work/expected.json" || fail "merged sweep.json differs from the unsharded run"
grep -q "resubmitted missing shards 2 (of 3)" "$work/s1/slurm/jobs.txt" || fail "jobs.txt does not record the retry"

# 2. Shard 3 of 4 fails every time: one retry, then the merge job fails naming it.
export FAKE_SBATCH_DIR="$work/fake2"
mkdir -p "$FAKE_SBATCH_DIR"
FAKE_SBATCH_FAIL_ALWAYS=3 "$src/scripts/slurm-sweep" --shards 4 --out "$work/s2" --sbnav "$sbnav" "${study[@]}" >/dev/null 2>&1 ||
  fail "slurm-sweep exited $? (the failure belongs to the merge job)"
[[ ! -e "$work/s2/sweep.json" ]] || fail "a sweep.json without shard 3"
grep -q "shards 3 (of 4) still missing after one resubmission" "$work/s2/logs/merge-retry.out" ||
  { cat "$work/s2/logs/merge-retry.out"; fail "the merge job does not name shard 3"; }
[[ "$(grep -c "script=shard.sh" "$FAKE_SBATCH_DIR/calls")" == 2 ]] || fail "more than one resubmission"

# 3. Bad input: nothing submitted, exit 2.
export FAKE_SBATCH_DIR="$work/fake3"
mkdir -p "$FAKE_SBATCH_DIR"
expect_2() {
  local msg="$1"
  shift
  set +e
  out="$("$src/scripts/slurm-sweep" "$@" 2>&1)"
  st=$?
  set -e
  [[ $st == 2 ]] || fail "exit $st, not 2, for: $* ($out)"
  [[ "$out" == *"$msg"* ]] || fail "no '$msg' in: $out"
  [[ ! -e "$FAKE_SBATCH_DIR/calls" ]] || fail "submitted for: $*"
}
expect_2 "'beacons.asv1.adaptive' has no key 'radiu_m'" --shards 2 --out "$work/s3" --sbnav "$sbnav" -- "$mission" --runs 2 --grid beacons.asv1.adaptive.radiu_m=1
expect_2 "must be a number, got 'x'" --shards 2 --out "$work/s3" --sbnav "$sbnav" -- "$mission" --runs 2 --grid acoustic.cycle_s=5,x
expect_2 "--shards must be a whole number in 1..10000" --shards 0 --out "$work/s3" --sbnav "$sbnav" "${study[@]}"
expect_2 "sets --shard, --out and --jobs itself" --shards 2 --out "$work/s3" --sbnav "$sbnav" "${study[@]}" --shard 1/2
expect_2 "give a new --out folder" --shards 3 --out "$work/s1" --sbnav "$sbnav" "${study[@]}"
echo "slurm-sweep: ok"
