# RDI DVL streaming PD6 over TCP (or `device: /dev/ttyS1` and `baud`).
host: 192.168.0.220
port: 9002
vehicle: auv1
stamp_source: receive
