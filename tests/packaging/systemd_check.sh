#!/usr/bin/env bash
# sbnav@auv under a real systemd: Debian 12 booted as PID 1 in a systemd-nspawn container, the
# sbnav package installed in it, the AUV's devices played by sbnav's emulators (the HIL world's
# simulator, DVL and modem emulators, as a unit of their own on another DDS domain). Checks:
#   - `systemctl start sbnav@auv` returns once the launcher said READY=1 (Type=notify), and
#     its status line says 4/4 running;
#   - a component killed with SIGKILL is restarted by the launcher (systemd's unit stays up),
#     and the death is in the journal at warning, under the launcher;
#   - the launcher killed with SIGKILL is restarted by systemd (NRestarts=1); the first bag,
#     cut when systemd killed what was left of the unit, is recovered in place before the
#     restart, and the new recorder continues in mission.1.mcap; both are valid bags with the
#     emulated DVL's velocities;
#   - each component's log is in the journal under its own name;
#   - `systemctl stop` ends it cleanly (Result=success: exit 143 is success).
# Exit 77 where the container cannot boot (no systemd-nspawn, not root, no cgroups).
#
#   tests/packaging/systemd_check.sh SBNAV.deb [ROOT_DIR]
set -euo pipefail
deb="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
root="${2:-/var/tmp/sbnav-systemd-root}"
[[ $(id -u) -eq 0 ]] || { echo "SKIP: needs root (systemd-nspawn)"; exit 77; }
for t in systemd-nspawn mmdebstrap nsenter; do
  command -v "$t" >/dev/null || { echo "SKIP: $t not installed (apt install systemd-container mmdebstrap util-linux)"; exit 77; }
done
fail=0
ok() { echo "ok    $*"; }
bad() { echo "FAIL  $*"; fail=1; }
nspawn_pid=""
cleanup() {
  if [[ -n "$nspawn_pid" ]] && kill -0 "$nspawn_pid" 2>/dev/null; then
    kill -TERM "$nspawn_pid" 2>/dev/null || true  # nspawn shuts the container down
    for _ in $(seq 100); do kill -0 "$nspawn_pid" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$nspawn_pid" 2>/dev/null || true
    wait "$nspawn_pid" 2>/dev/null || true
  fi
  for m in proc dev/pts dev; do umount "$root/$m" 2>/dev/null || true; done
  rm -rf --one-file-system "$root"
  rm -f "$root.console.log" "$root.bag-info.txt"
}
trap cleanup EXIT
trap 'echo "FAIL  stopped at line $LINENO: $BASH_COMMAND"' ERR
t0=$(date +%s)

# The root: Debian 12 with systemd, and the package with its dependencies from Debian.
rm -rf --one-file-system "$root"
mmdebstrap --quiet --variant=minbase --include=systemd,systemd-sysv,dbus,procps bookworm "$root" \
  /etc/apt/sources.list.d/debian.sources
cp "$deb" "$root/tmp/"
mount -t proc proc "$root/proc"; mount --bind /dev "$root/dev"; mount --bind /dev/pts "$root/dev/pts"
# mmdebstrap leaves no package lists behind: fetch them, then the package's dependencies.
chroot "$root" sh -c "apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends /tmp/$(basename "$deb")" \
  > "$root/tmp/install.log" 2>&1 || { tail "$root/tmp/install.log"; echo "FAIL  install"; exit 1; }
for m in dev/pts dev proc; do umount "$root/$m"; done
ok "root with systemd and sbnav ($(( $(date +%s) - t0 )) s)"

# This host is the AUV, on a DDS domain of its own; its devices are on 127.0.0.1.
sed -i 's/^SBNAV_HOST=.*/SBNAV_HOST=auv/; s/^#SBNAV_DOMAIN=.*/SBNAV_DOMAIN=57/' "$root/etc/default/sbnav"
sed -i 's/^host: .*/host: 127.0.0.1/' "$root/etc/sbnav/params/auv_dvl.yaml" "$root/etc/sbnav/params/auv_modem.yaml"
sed -i 's/^port: .*/port: 9200/' "$root/etc/sbnav/params/auv_modem.yaml"
# The world: the HIL world's simulator (hil_short, UTC, real time) and the DVL and modem emulators
# (no GNSS emulator: the ASV is not here, so every truth topic needs one reader, not two).
mkdir -p "$root/var/lib/sbnav-world"
cat > "$root/var/lib/sbnav-world/world.yaml" <<'Y'
launch: world
processes:
  - name: sim
    command: [sbnav, component, sim, --params, /usr/share/sbnav/launch/hil/params/world_sim.yaml,
              --set, mission=/usr/share/sbnav/missions/hil_short.yaml, --set, out=/var/lib/sbnav-world/sim,
              --set, recorders=0, --set, truth_readers=1]
    role: main
    restart: {max_restarts: 0}
    output: journal
  - name: modems
    command: [sbnav, component, modem_emulator, --params, /usr/share/sbnav/launch/hil/params/world_modems.yaml]
    output: journal
  - name: dvl_emulator
    command: [sbnav, component, pd6_emulator, --params, /usr/share/sbnav/launch/hil/params/world_dvl.yaml]
    output: journal
Y
cat > "$root/etc/systemd/system/sbnav-world.service" <<'U'
[Unit]
Description=sbnav test world: simulator and device emulators
[Service]
Type=notify
Environment=SBNAV_DOMAIN=58
WorkingDirectory=/var/lib/sbnav-world
ExecStart=/usr/bin/sbnav launch /var/lib/sbnav-world/world.yaml
U

# Boot it.
systemd-nspawn -q -D "$root" --register=no --keep-unit -b > "$root.console.log" 2>&1 &
nspawn_pid=$!
leader=""
for _ in $(seq 200); do
  leader="$(pgrep -P "$nspawn_pid" | head -1 || true)"
  [[ -n "$leader" ]] && break
  sleep 0.1
done
[[ -n "$leader" ]] || { cat "$root.console.log"; echo "SKIP: the container did not start"; exit 77; }
inside() { nsenter --target "$leader" --mount --uts --ipc --net --pid -- /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin LANG=C.UTF-8 "$@"; }
state=""
for _ in $(seq 300); do
  state="$(inside systemctl is-system-running 2>/dev/null || true)"
  [[ "$state" == running || "$state" == degraded ]] && break
  sleep 0.2
done
if [[ "$state" != running && "$state" != degraded ]]; then
  tail -20 "$root.console.log"; echo "SKIP: systemd did not boot in the container ($state)"; exit 77
fi
ok "systemd booted as PID 1 in the container ($state)"
show() { inside systemctl show -P "$2" "$1"; }

inside systemctl start sbnav-world.service || bad "sbnav-world did not start"
if inside systemctl start sbnav@auv.service; then
  ok "systemctl start sbnav@auv returned: $(show sbnav@auv.service ActiveState), '$(show sbnav@auv.service StatusText)'"
else
  inside journalctl -u sbnav@auv --no-pager | tail -20
  bad "systemctl start sbnav@auv"
fi
[[ "$(show sbnav@auv.service StatusText)" == "4/4 running, 0 restarts" ]] || bad "status '$(show sbnav@auv.service StatusText)'"
[[ "$(show sbnav@auv.service Type)" == notify ]] || bad "not Type=notify"

# A component killed: the launcher restarts it, the unit stays up.
main1="$(show sbnav@auv.service MainPID)"
dvl="$(inside pgrep -f '^/usr/bin/sbnav component pd6 ' | head -1)"
[[ -n "$dvl" ]] || bad "no dvl process"
inside kill -KILL "$dvl"
restarted=0
for _ in $(seq 150); do
  [[ "$(show sbnav@auv.service StatusText)" == "4/4 running, 1 restart" ]] && { restarted=1; break; }
  sleep 0.1
done
if (( restarted )) && [[ "$(show sbnav@auv.service MainPID)" == "$main1" ]]; then
  ok "killed dvl (pid $dvl) restarted by the launcher: '$(show sbnav@auv.service StatusText)'"
else
  bad "dvl not restarted by the launcher: '$(show sbnav@auv.service StatusText)'"
fi
inside journalctl -u sbnav@auv -p warning --no-pager -o cat | grep -q "dvl: pid $dvl ended, signal 9" \
  && ok "its death is in the journal at warning" || bad "no warning for the death in the journal"
sleep 3  # let the recorder write a few chunks

# The launcher killed: systemd restarts it; the new recorder continues in mission.1.mcap.
inside kill -KILL "$main1"
up=0
for _ in $(seq 300); do
  m="$(show sbnav@auv.service MainPID)"
  if [[ "$m" != 0 && "$m" != "$main1" && "$(show sbnav@auv.service ActiveState)" == active ]]; then up=1; break; fi
  sleep 0.1
done
(( up )) && [[ "$(show sbnav@auv.service NRestarts)" == 1 ]] \
  && ok "killed launcher (pid $main1) restarted by systemd: pid $(show sbnav@auv.service MainPID), NRestarts=1" \
  || bad "launcher not restarted: $(show sbnav@auv.service ActiveState) NRestarts=$(show sbnav@auv.service NRestarts)"
sleep 4
bags="$(inside sh -c 'ls /var/lib/sbnav/bags/*/auv/*.mcap' 2>/dev/null | grep -v '\.cut\.mcap$' || true)"
cut="$(inside sh -c 'ls /var/lib/sbnav/bags/*/auv/*.cut.mcap' 2>/dev/null || true)"
echo "      bags: $(echo $bags)"
if echo "$bags" | grep -q '/mission.mcap$' && echo "$bags" | grep -q '/mission.1.mcap$'; then
  ok "the bag continues in mission.1.mcap"
  # The first recorder died with its launcher (systemd SIGKILLs what is left of a unit whose
  # main process died, KillMode=mixed): the restart's ExecStartPre made its bag valid again.
  [[ "$cut" == */mission.cut.mcap ]] && ok "the restart recovered the cut first bag in place (original kept as mission.cut.mcap)" \
    || echo "      (the first bag was closed: no mission.cut.mcap)"
  b1="$(echo "$bags" | grep '/mission.1.mcap$')"
  inside sh -c "sleep 1; systemctl stop sbnav@auv.service"
  inside sbnav bag info "$b1" > "$root.bag-info.txt" 2>&1 && ok "mission.1.mcap is a valid bag: $(grep -m1 -i 'messages' "$root.bag-info.txt" | tr -s ' ')" \
    || { cat "$root.bag-info.txt"; bad "mission.1.mcap is not a valid bag"; }
  # The devices were the emulators: the DVL driver's velocities are in the bags.
  dvl_msgs=0
  for b in $bags; do
    if ! inside sbnav bag info "$b" > "$root.bag-info.txt" 2>&1; then
      bad "$(basename "$b") is not a valid bag: $(tail -1 "$root.bag-info.txt")"
      continue
    fi
    n="$(awk '$2 == "rt/sbnav/auv1/dvl" {print $5}' "$root.bag-info.txt")"
    echo "      $(basename "$b"): $(grep -m1 '^messages:' "$root.bag-info.txt" | tr -s ' '), ${n:-0} on rt/sbnav/auv1/dvl"
    dvl_msgs=$(( dvl_msgs + ${n:-0} ))
  done
  if (( dvl_msgs > 0 )); then
    ok "$dvl_msgs DVL velocities from the emulated PD6 in the bags"
  else
    bad "no DVL velocities in the bags"
    inside journalctl -u sbnav@auv -t dvl --no-pager -o cat | tail -8 | sed 's/^/      dvl: /'
    inside journalctl -u sbnav-world --no-pager -o cat | tail -12 | sed 's/^/      world: /'
  fi
else
  bad "no mission.1.mcap next to mission.mcap"
  inside systemctl stop sbnav@auv.service || true
fi
[[ "$(show sbnav@auv.service Result)" == success && "$(show sbnav@auv.service ActiveState)" == inactive ]] \
  && ok "systemctl stop: inactive, Result=success" || bad "after stop: $(show sbnav@auv.service ActiveState) $(show sbnav@auv.service Result)"
for p in dvl modem estimator recorder; do
  n="$(inside journalctl -u sbnav@auv -t "$p" --no-pager -o cat | wc -l)"
  (( n > 0 )) && ok "journal: $n lines from $p" || bad "journal: nothing from $p"
done
inside journalctl -u sbnav@auv -t recorder --no-pager -o cat | head -3 | sed 's/^/      /'
echo "systemd check: $(( $(date +%s) - t0 )) s, $([[ $fail == 0 ]] && echo passed || echo FAILED)"
if (( fail )); then
  echo "--- journal of sbnav@auv:"; inside journalctl -u sbnav@auv --no-pager | tail -40
  echo "--- console:"; tail -20 "$root.console.log"
fi
exit $fail
