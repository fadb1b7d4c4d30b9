# tests for dds
