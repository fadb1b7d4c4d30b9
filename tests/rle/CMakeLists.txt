# tests for rle
