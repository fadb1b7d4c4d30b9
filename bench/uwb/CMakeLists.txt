# bench for uwb
