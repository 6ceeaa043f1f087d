#!/usr/bin/env bash
# CTest driver of the live bridge's tests with Foxglove's official WebSocket client: installs the
# pinned npm packages into WORKDIR (npm ci from package-lock.json, once), then runs a scenario.
# Exit 77 (skip) without node >= 20 / npm or registry.
#
#   ctest_check.sh run    SBNAV WORKDIR MISSION RATE    a mission with one client subscribed from
#                                                       the start: counts equal the recorder's, 0
#                                                       dropped, LocationFix round trip <= 1 mm
#   ctest_check.sh load   SBNAV WORKDIR MISSION RATE    10 clients, one never reads
#   ctest_check.sh play   SBNAV WORKDIR BAG RATE        a client watches `sbnav bag play --live`
#   ctest_check.sh faults SBNAV WORKDIR                 bad frames against a bridge alone
set -euo pipefail
scenario="$1" sbnav="$2" work="$3"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
# shellcheck source=../npm-checks.sh
source "$here/../npm-checks.sh"
npm_check_setup "$here" "$work" foxglove-check.mjs
check="$work/foxglove-check.mjs"
# A free TCP port of this namespace (the kernel's pick, released at once).
port="$(node -e 'const s=require("net").createServer().listen(0,"127.0.0.1",()=>{console.log(s.address().port);s.close()})')"
url="ws://127.0.0.1:$port"
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; }
trap cleanup EXIT

case "$scenario" in
  run|load)
    mission="$4" rate="$5" out="$work/$scenario-run"
    rm -rf "$out"
    clients=1
    if [[ $scenario == run ]]; then
      node "$check" client "$url" --out "$work/client.json" & pids+=($!)
    else
      # The mission waits for the 9 clients that read: the stalled one stops reading at the
      # first message and would never subscribe to the channels advertised after it.
      clients=9
      node "$check" load "$url" --clients 10 --stalled 1 --out "$work/load.json" & pids+=($!)
    fi
    node_pid=${pids[-1]}
    status=0
    "$sbnav" run "$mission" --rate "$rate" --live "$port" --live-bind 127.0.0.1 --live-wait-clients "$clients" \
      --out "$out" --no-render -q || status=$?
    wait "$node_pid" || { echo "node client failed"; exit 1; }
    pids=()
    if (( status != 0 )); then echo "sbnav run failed ($status)"; tail -20 "$out/logs/bridge.log" || true; exit 1; fi
    if [[ $scenario == run ]]; then
      datum="$(node -e 'const y=require("fs").readFileSync(process.argv[1],"utf8").match(/^datum_(lat_deg|lon_deg|alt_m): *(.*)$/mg)||[];const d={};for(const l of y){const [k,v]=l.split(/: */);d[k]=v}console.log([d.datum_lat_deg,d.datum_lon_deg,d.datum_alt_m].join(","))' "$out/internal/params/bridge.yaml")"
      "$sbnav" bag cat "$out/mission.mcap" --topic rt/sbnav/health --json > "$work/bag-health.jsonl"
      node "$check" verify "$work/client.json" "$out/summary.json" --datum "$datum" --bag-health "$work/bag-health.jsonl"
    else
      node -e '
        const fs = require("fs");
        const load = JSON.parse(fs.readFileSync(process.argv[1])), s = JSON.parse(fs.readFileSync(process.argv[2]));
        const recorded = {};
        for (const [t, e] of Object.entries(s.messages)) recorded[t] = e.recorded;
        const problems = [];
        load.forEach((c, i) => {
          if (c.errors.length) problems.push(`client ${i}: ${c.errors[0]}`);
          if (c.stalled) return;
          // (Health, within 3: the bridge stops after the recorder and its own last Health reaches
          // the clients but not the bag, and the stalled client counts towards the 9 the first
          // Health readers wait for, so a reader may subscribe a Health or two late. The run
          // scenario checks Health message by message.)
          for (const [t, n] of Object.entries(recorded)) {
            const got = c.counts[t] ?? 0;
            if (t === "rt/sbnav/health" ? Math.abs(got - n) > 3 : got !== n) problems.push(`client ${i}: ${t}: ${got} of ${n}`);
          }
        });
        const total = Object.values(recorded).reduce((a, b) => a + b, 0);
        const stalled = load.filter((c) => c.stalled).map((c) => c.received);
        if (s.messages_lost !== 0) problems.push(`sbnav run lost ${s.messages_lost} on DDS`);
        if (!(s.live.dropped > 0)) problems.push(`the stalled client dropped nothing (${s.live.dropped}): no back-pressure tested`);
        console.log(`load: ${load.length} clients; the ${load.length - stalled.length} readers got all ${total} recorded messages each; ` +
                    `the stalled one received ${stalled} and the bridge dropped ${s.live.dropped} for it; DDS lost ${s.messages_lost}`);
        if (problems.length) { console.log(problems.join("\n")); process.exit(1); }' "$work/load.json" "$out/summary.json"
    fi
    ;;
  play)
    # ctest_check.sh play SBNAV WORKDIR BAG RATE: a client watches a bag played at RATE x its
    # recorded speed (--fast would outrun a node client: the bridge then drops, by design).
    bag="$4" rate="$5"
    node "$check" client "$url" --out "$work/play-client.json" & pids+=($!)
    node_pid=${pids[-1]}
    "$sbnav" bag play "$bag" --rate "$rate" --live "$port" --live-bind 127.0.0.1 --live-wait-clients 1 > "$work/play.txt"
    wait "$node_pid" || { echo "node client failed"; exit 1; }
    pids=()
    "$sbnav" bag info "$bag" --json > "$work/play-info.json"
    node -e '
      const fs = require("fs");
      const c = JSON.parse(fs.readFileSync(process.argv[1])), info = JSON.parse(fs.readFileSync(process.argv[2]));
      const problems = [...c.errors];
      let n = 0, topics = 0;
      for (const ch of info.channels) {
        const t = ch.topic, want = ch.message_count, got = c.counts[t] ?? 0;
        topics++; n += got;
        // The bridge serves its own Health on the same topic besides the played one.
        if (t === "rt/sbnav/health" ? got < want : got !== want) problems.push(`${t}: ${got} of ${want}`);
      }
      if (problems.length) { console.log(problems.join("\n")); process.exit(1); }
      console.log(`bag play --live: ${topics} topics, ${n} messages decoded, every played message received`);' \
      "$work/play-client.json" "$work/play-info.json"
    ;;
  faults)
    printf 'port: %s\nbind: "127.0.0.1"\nmax_request_bytes: 65536\nmax_clients: 4\n' "$port" > "$work/bridge-faults.yaml"
    "$sbnav" component bridge --params "$work/bridge-faults.yaml" > "$work/bridge-faults.log" 2>&1 & pids+=($!)
    bridge_pid=${pids[-1]}
    status=0
    node "$check" faults "$url" --out "$work/faults.json" --oversize 1048576 || status=$?
    if ! kill -0 "$bridge_pid" 2>/dev/null; then echo "the bridge died"; tail -20 "$work/bridge-faults.log"; exit 1; fi
    kill -TERM "$bridge_pid"
    bstatus=0
    wait "$bridge_pid" || bstatus=$?
    pids=()
    if (( bstatus != 0 )); then echo "the bridge exited $bstatus"; tail -20 "$work/bridge-faults.log"; exit 1; fi
    # A second bridge on the same port: the error says so, exit 1.
    "$sbnav" component bridge --params "$work/bridge-faults.yaml" > "$work/bridge-a.log" 2>&1 & pids+=($!)
    for _ in $(seq 100); do grep -q "listening on" "$work/bridge-a.log" && break; sleep 0.1; done
    taken=0
    "$sbnav" component bridge --params "$work/bridge-faults.yaml" > "$work/bridge-b.log" 2>&1 || taken=$?
    kill -TERM "${pids[-1]}"; wait "${pids[-1]}" || true; pids=()
    if (( taken != 1 )) || ! grep -q "is taken" "$work/bridge-b.log"; then
      echo "port taken: exit $taken, expected 1 with the reason:"; cat "$work/bridge-b.log"; exit 1
    fi
    echo "port taken: exit 1, $(grep -o 'port [0-9]* on [^ ]* is taken[^:]*' "$work/bridge-b.log" | head -1)"
    exit "$status"
    ;;
  *) echo "unknown scenario $scenario"; exit 2 ;;
esac
