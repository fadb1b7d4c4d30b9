# tests for pomfile
