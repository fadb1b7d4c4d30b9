pomnet_test(NAME dds_test SOURCES dds_test.cpp DEPS pomnet::dds)
pomnet_test(NAME dds_profile_env_test SOURCES dds_profile_env_test.cpp DEPS pomnet::dds)

# pomnet dds-check over the loopback profile: exit 0 when every sample of
# every topic arrived.
add_test(NAME pomnet_dds_check_runs
         COMMAND pomnet dds-check --samples 5 --timeout 60
                 --profile ${CMAKE_SOURCE_DIR}/deploy/profiles/loopback.xml --domain 97)
set_tests_properties(pomnet_dds_check_runs PROPERTIES TIMEOUT 120 PASS_REGULAR_EXPRESSION "OK, every sample arrived")
