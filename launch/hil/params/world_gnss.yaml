# The ASV's GNSS receiver: NMEA at 1 Hz for gpsd, positions from the ASV's truth through the
# mission datum (the same as in the vehicles' parameter files). The simulator's stamps are
# UTC already, so the epoch is the Unix epoch.
vehicle: asv1
bind: 127.0.0.1
port: 10110
period_s: 1
sigma_h_m: 0.02
datum_lat_deg: 43.0
datum_lon_deg: 131.9
epoch_utc: "1970-01-01T00:00:00Z"
