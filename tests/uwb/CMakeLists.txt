# tests for uwb
