#!/usr/bin/env bash
# CTest group `slurm` (issue 19): a real single-node Slurm cluster from Debian's slurm-wlm and
# munge, on localhost, with a generated slurm.conf (no systemd, no cgroups: proctrack/linuxproc,
# task/none, no accounting). munged, slurmctld and slurmd run from a temporary folder on ports
# of their own and are stopped by pid at the end. Then:
#   1. scripts/slurm-sweep runs a 3 x 4-seed grid of novik_bay_2014 as an array of 4 shards and
#      a merge job; the merged sweep.json equals the unsharded `sbnav sweep`, wall_s aside;
#   2. the same study with one array task cancelled by scancel before it ran: the merge job
#      resubmits that shard once, and the result is again byte-identical.
# Exit 77 (skip) without root, without the daemons, or when they cannot start here.
#
#   slurm_cluster_check.sh SOURCE_DIR SBNAV_BINARY
set -euo pipefail
src="$1"; sbnav="$2"
[[ $(id -u) -eq 0 ]] || { echo "SKIP: the single-node cluster runs its daemons as root"; exit 77; }
for t in munged slurmctld slurmd sbatch squeue scancel scontrol; do
  command -v "$t" >/dev/null || { echo "SKIP: $t not installed (apt install slurm-wlm munge)"; exit 77; }
done
d="$(mktemp -d /tmp/sbnav-slurm.XXXXXX)"
chmod 755 "$d"  # munged wants its socket folder searchable by all
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done; kill -9 "$p" 2>/dev/null || true; done
  rm -rf "$d"
}
trap cleanup EXIT
mkdir -p "$d/state" "$d/spool" "$d/log"
# Ports of our own (a free pair above 40000), so that a real cluster's daemons are not touched.
port=$(( 40000 + (RANDOM % 10000) * 2 ))
while ss -ltn 2>/dev/null | awk '{print $4}' | grep -qE ":($port|$((port + 1)))\$"; do port=$((port + 2)); done
host="$(hostname)"
cpus="$(nproc)"
head -c 1024 /dev/urandom > "$d/munge.key"
chmod 600 "$d/munge.key"
munged --key-file="$d/munge.key" --socket="$d/munge.sock" --pid-file="$d/munged.pid" \
  --log-file="$d/log/munged.log" --seed-file="$d/munge.seed" \
  || { echo "SKIP: munged does not start here"; cat "$d/log/munged.log" 2>/dev/null; exit 77; }
pids+=("$(cat "$d/munged.pid")")
cat > "$d/slurm.conf" <<EOF
ClusterName=sbnavtest
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$d/munge.sock
CredType=cred/munge
StateSaveLocation=$d/state
SlurmdSpoolDir=$d/spool
SlurmctldPidFile=$d/slurmctld.pid
SlurmdPidFile=$d/slurmd.pid
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmctldLogFile=$d/log/slurmctld.log
SlurmdLogFile=$d/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
NodeName=$host CPUs=$cpus RealMemory=2000 State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$d/slurm.conf"
slurmctld -f "$SLURM_CONF" || { echo "SKIP: slurmctld does not start here"; exit 77; }
for _ in $(seq 50); do [[ -s "$d/slurmctld.pid" ]] && break; sleep 0.1; done
pids+=("$(cat "$d/slurmctld.pid")")
slurmd -f "$SLURM_CONF" || { echo "SKIP: slurmd does not start here"; tail "$d/log/slurmd.log"; exit 77; }
for _ in $(seq 50); do [[ -s "$d/slurmd.pid" ]] && break; sleep 0.1; done
pids+=("$(cat "$d/slurmd.pid")")
up=0
for _ in $(seq 100); do
  [[ "$(sinfo -h -o %t 2>/dev/null)" == idle ]] && { up=1; break; }
  sleep 0.2
done
(( up )) || { echo "SKIP: the node did not come up"; tail "$d/log/slurmctld.log" "$d/log/slurmd.log"; exit 77; }
echo "ok    single-node cluster up: $(sinfo -h -o '%P %D node(s) %c cpus %t') (ports $port, $((port + 1)))"

fail=0
study=("$src/missions/novik_bay_2014.yaml" --runs 4 --grid beacons.asv1.adaptive.radius_m=30,60,120)
"$sbnav" sweep "${study[@]}" -q --out "$d/plain" > /dev/null
strip() { python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); d.pop("wall_s",None); print(json.dumps(d,sort_keys=True))' "$1"; }
# Waits for every job of this cluster to leave the queue.
drain() {
  for _ in $(seq 600); do
    [[ -z "$(squeue -h -o %i 2>/dev/null)" ]] && return 0
    sleep 0.2
  done
  echo "FAIL  jobs still queued:"; squeue; return 1
}

# 1. The study as 4 array tasks and a merge job.
"$src/scripts/slurm-sweep" --shards 4 --out "$d/study" --sbnav "$sbnav" -- "${study[@]}" | sed 's/^/      /'
drain || fail=1
st="$("$src/scripts/slurm-sweep" --status "$d/study")"
[[ "$st" == *"4 of 4 shards finished; merged: $d/study/sweep.json"* ]] && echo "ok    --status: $st" || { echo "FAIL  --status: $st"; fail=1; }
if [[ -f "$d/study/sweep.json" ]] && [[ "$(strip "$d/study/sweep.json")" == "$(strip "$d/plain/sweep.json")" ]]; then
  echo "ok    4 shards merged by the merge job: sweep.json identical to the unsharded run (wall_s aside)"
else
  echo "FAIL  the merged sweep.json differs from the unsharded run or is missing"; ls "$d/study" "$d/study/shards" "$d/study/logs" || true
  cat "$d/study/logs/"*.out 2>/dev/null | tail -20; fail=1
fi

# 2. A task cancelled before it ran (every job held back 4 s by --begin): resubmitted once.
"$src/scripts/slurm-sweep" --shards 4 --out "$d/cancel" --sbnav "$sbnav" --sbatch-arg=--begin=now+4 -- "${study[@]}" \
  > "$d/cancel.txt"
sed 's/^/      /' "$d/cancel.txt"
array="$(sed -n 's/^job array \([0-9]*\):.*/\1/p' "$d/cancel.txt")"
scancel "${array}_2"
echo "      scancel ${array}_2"
st="$("$src/scripts/slurm-sweep" --status "$d/cancel")"
[[ "$st" == *"0 of 4 shards finished"*"not merged yet"* ]] && echo "ok    --status while held: $st" || { echo "FAIL  --status while held: $st"; fail=1; }
drain || fail=1
if grep -q "resubmitted missing shards 2 (of 4)" "$d/cancel/slurm/jobs.txt" 2>/dev/null; then
  echo "ok    the merge job resubmitted the cancelled shard 2 once"
else
  echo "FAIL  no resubmission of shard 2"; cat "$d/cancel/slurm/jobs.txt" 2>/dev/null; fail=1
fi
if [[ -f "$d/cancel/sweep.json" ]] && [[ "$(strip "$d/cancel/sweep.json")" == "$(strip "$d/plain/sweep.json")" ]]; then
  echo "ok    after the resubmission, sweep.json identical to the unsharded run"
else
  echo "FAIL  no complete sweep.json after the resubmission"; cat "$d/cancel/logs/"*.out 2>/dev/null | tail -20; fail=1
fi
exit $fail
