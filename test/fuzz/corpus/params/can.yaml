# The socketcan backend (issue 5; docs/can-protocol.md). The interface's own bit rates are
# set with ip link (ip link set can0 up type can bitrate 1000000 dbitrate 5000000 fd on);
# the two here are for the bus-load check at start-up.
can:
  interface: vcan0               # can0 on the rig (launch/rig.launch)
  layout: fd                     # fd: one frame per message (2 kHz: 57 % of 1/5 Mbit/s);
                                 # classic: 8-byte frames (a 500 Hz exchange at most)
  nominal_bitrate_bps: 1000000
  data_bitrate_bps: 5000000
  exchange_divider: 1            # one exchange every N loop cycles
  max_bus_load: 0.70             # a heavier configuration is refused at start-up
  sensor_timeout_exchanges: 20   # no complete gap group for this many exchanges (10 ms at
                                 # 2 kHz): a fault latches and the platform lands; the old
                                 # readings count as invalid until new ones come
  amp_timeout_s: 0.05            # no amplifier heartbeat (100 Hz) for this long: fault
  startup_timeout_s: 2.0         # the rig must answer within this at start-up
  status_every: 10               # the rig sends AMP_STATUS every N exchanges
