controller: {bandwidth_trans_hz: [1, 2]}
