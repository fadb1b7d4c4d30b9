add_subdirectory(pom)
add_subdirectory(align)
