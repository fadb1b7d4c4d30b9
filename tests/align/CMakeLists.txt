# align tests
