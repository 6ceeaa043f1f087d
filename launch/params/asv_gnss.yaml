# gpsd on the ASV (gpsd -N /dev/ttyUSB0, or its system service) -> GnssFix on rt/sbnav/asv1/gnss.
host: 127.0.0.1
port: 2947
vehicle: asv1
datum_lat_deg: 43.0          # local NED origin of the mission area
datum_lon_deg: 131.9
datum_alt_m: 0.0
