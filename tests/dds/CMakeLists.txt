pomnet_test(NAME dds_test SOURCES dds_test.cpp DEPS pomnet::dds)
pomnet_test(NAME dds_profile_env_test SOURCES dds_profile_env_test.cpp DEPS pomnet::dds)

# The README's demo command, over the loopback profile: exit 0 when every
# sample of every topic arrived.
add_test(NAME pomnet_demo_runs
         COMMAND pomnet demo --samples 5 --timeout 60 --profile ${CMAKE_SOURCE_DIR}/deploy/profiles/loopback.xml --domain 97)
set_tests_properties(pomnet_demo_runs PROPERTIES TIMEOUT 120 PASS_REGULAR_EXPRESSION "OK, every sample arrived")
