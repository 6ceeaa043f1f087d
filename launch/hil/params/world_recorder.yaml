# Everything the world host sees (the ground truth, the emulators' health) into a bag.
output: mission.mcap
