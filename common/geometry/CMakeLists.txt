# pomnet::geometry — filled in by its issue
