# The AUV's modem in the vehicle role: a ping every period_s, the reply's position and the
# propagation time -> AcousticRange on rt/sbnav/auv1/range.
role: vehicle
host: 192.168.0.210
port: 9200
vehicle: auv1
own_address: 1
peer_address: 2
beacon_id: 1
period_s: 10.0
sound_speed_mps: 1500.0
time_unit: us
datum_lat_deg: 43.0
datum_lon_deg: 131.9
psk_hex: "000102030405060708090a0b0c0d0e0f"   # EXAMPLE: replace with the mission key
# Relay: each ping carries the latest estimate of this estimator (NavEstimate on
# rt/sbnav/auv1/nav: dr, ekf or pf; "" sends none); the ASV publishes it on
# rt/sbnav/auv1/nav_relay. An estimate older than relay_max_age_s is not sent (counted).
relay_estimator: ekf
relay_max_age_s: 60.0
