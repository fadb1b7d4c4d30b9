add_subdirectory(pom)
