# Two EvoLogics S2C modems linked by the emulated channel: address 1 on the AUV (port 9200),
# address 2 on the ASV (port 9201). The channel's errors are hil_short's acoustic section:
# sound speed 1490 m/s, 0.05 m of range noise (as one-way time), 10 % lost, 3 % multipath
# 1-30 m long, 400 m range.
addresses: "1,2"
vehicles: "auv1,asv1"
ports: "9200,9201"
bind_address: 0.0.0.0
sound_speed_mps: 1490
time_noise_s: 0.0000335570
loss_probability: 0.10
multipath_probability: 0.03
multipath_min_m: 1
multipath_max_m: 30
max_range_m: 400
seed: 7
