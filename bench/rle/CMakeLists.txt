# bench for rle
