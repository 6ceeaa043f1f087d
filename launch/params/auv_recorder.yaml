# Every topic this vehicle sees, into a bag; a restart continues in mission.1.mcap.
output: bags/auv/mission.mcap
stats_file: bags/auv/stats-recorder.json
