# bench for eval
