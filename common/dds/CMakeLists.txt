# pomnet::dds — filled in by its issue
