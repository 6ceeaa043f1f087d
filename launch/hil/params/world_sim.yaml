# The world's simulator: ground truth only (no sensor topics), stamped in UTC and paced at
# real time, 5 s after its readers matched so that the vehicles' drivers have connected to the
# emulators. Its truth readers: the modem, DVL and GNSS emulators and the recorder.
mission: missions/hil_short.yaml
clock: utc
sensors: false
start_delay_s: 5
truth_period_s: 0.1
recorders: 1
truth_readers: 3
timeout_s: 60
