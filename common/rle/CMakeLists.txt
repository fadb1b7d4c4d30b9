# pomnet::rle — filled in by its issue
