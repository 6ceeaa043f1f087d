# The ASV's EvoLogics S2C modem in the beacon role: answers each ping with its position.
role: beacon
host: 192.168.0.209          # the modem's Ethernet address (factory default 192.168.0.209:9200)
port: 9200
vehicle: asv1
own_address: 2
peer_address: 1
beacon_vehicle: asv1         # whose GnssFix gives the position
datum_lat_deg: 43.0
datum_lon_deg: 131.9
transducer_depth_m: 1.5
period_s: 10.0               # the AUV's ranging cycle: older pings are refused (max_packet_age_s)
psk_hex: "000102030405060708090a0b0c0d0e0f"   # EXAMPLE: replace with the mission key (same on both vehicles), keep it out of git
# Relay: the AUV's estimates carried by its pings -> NavEstimate (estimator "relay") on
# rt/sbnav/auv1/nav_relay; "" only counts them (estimates_received).
relay_vehicle: auv1
