# The common library, one target per concern. Pure ones (core, options, rle, geometry,
# pomfile) never include Fast DDS, generated IDL headers or spdlog.
add_subdirectory(core)
add_subdirectory(options)
add_subdirectory(rle)
add_subdirectory(geometry)
add_subdirectory(config)
add_subdirectory(pomfile)
add_subdirectory(dds)
add_subdirectory(mcap)
