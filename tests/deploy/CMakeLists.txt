# deployment tests
