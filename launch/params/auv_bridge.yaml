# The AUV's live bridge: every topic this host sees, and the Map/3D/Log channels, on
# ws://<host>:8765 (Foxglove: Open connection -> Foxglove WebSocket). docs/bridge.md.
bind: "0.0.0.0"
port: 8765
max_clients: 8
topics: "rt/sbnav/.*"
# The mission datum (local NED origin), as in auv_modem.yaml.
datum_lat_deg: 43.0
datum_lon_deg: 131.9
datum_alt_m: 0.0
