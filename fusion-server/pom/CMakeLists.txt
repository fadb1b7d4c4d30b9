# pomnet::pom — the POM solver
