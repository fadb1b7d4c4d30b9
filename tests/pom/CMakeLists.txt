# Unit tests of the POM solver, UWB term and detections on hand-made rooms.
pomnet_test(NAME test_pom SOURCES solver_test.cpp camera_view_test.cpp kernel_targets_test.cpp uwb_term_test.cpp
  detections_test.cpp
  DEPS pomnet::pom)

# The original program's own test (../shared/pom-reference), run through the
# real `pomnet pom` executable with both solvers (not in POMNET_PURE_ONLY
# builds, which have no executables).
if(TARGET pomnet)
  pomnet_test(NAME test_pom_reference SOURCES reference_test.cpp DEPS pomnet::pomfile)
  target_compile_definitions(test_pom_reference PRIVATE POMNET_EXE="$<TARGET_FILE:pomnet>")
  add_dependencies(test_pom_reference pomnet)
endif()
