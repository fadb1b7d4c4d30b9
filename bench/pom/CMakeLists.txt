# bench for pom
