# bench for sim
