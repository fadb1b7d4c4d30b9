# record bench
