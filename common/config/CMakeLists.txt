# pomnet::config — filled in by its issue
