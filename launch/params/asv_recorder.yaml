# Every topic this vehicle sees, into a bag; a restart continues in mission.1.mcap.
output: bags/asv/mission.mcap
stats_file: bags/asv/stats-recorder.json
