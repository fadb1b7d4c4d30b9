# pomnet::pomfile — the reference POM program's configuration format (.pom):
# read, write, and the %c %f %i file-name formats. Pure: standard library only.
pomnet_library(NAME pomfile
  SOURCES src/pom_file.cpp
  PUBLIC_DEPS pomnet::core)
