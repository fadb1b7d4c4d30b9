# tests for pom
