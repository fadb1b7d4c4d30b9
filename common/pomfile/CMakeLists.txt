# pomnet::pomfile — filled in by its issue
