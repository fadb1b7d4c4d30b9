# record/replay tests
