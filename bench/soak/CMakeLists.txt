# The soak and chaos bench (soak.py) is run by hand: an hour by default
# (bench/soak/README.md). ctest only smoke-tests the script: a 6 s clip
# looped for 24 s with two kills, the whole report printed (PASS or FAIL:
# the figures of a loaded test machine are not the bench's).
if(POMNET_BUILD_TESTS)
  find_package(Python3 COMPONENTS Interpreter)
  if(Python3_FOUND)
    add_test(NAME soak_smoke
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/soak.py
        --bin-dir ${CMAKE_BINARY_DIR} --sim-duration 6 --duration 24 --warmup 4 --sample-every 2
        --chaos --chaos-interval 6 --domain lease --out ${CMAKE_CURRENT_BINARY_DIR}/soak_smoke)
    set_tests_properties(soak_smoke PROPERTIES TIMEOUT 120 LABELS soak
      PASS_REGULAR_EXPRESSION "soak: (PASS|FAIL)"
      FAIL_REGULAR_EXPRESSION "Traceback")
  endif()
endif()
