pomnet_test(NAME dds_test SOURCES dds_test.cpp DEPS pomnet::dds)
pomnet_test(NAME dds_profile_env_test SOURCES dds_profile_env_test.cpp DEPS pomnet::dds)

# The small DDS demo of the Foundation issue over the loopback profile: exit 0
# when every sample of every topic arrived. It is `pomnet dds-check` once the
# full room demo has taken the name `pomnet demo`, `pomnet demo` before that.
set(_cmd_list "${CMAKE_SOURCE_DIR}/tools/include/pomnet/tools/command_list.inc")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${_cmd_list}")
file(READ "${_cmd_list}" _commands)
if(_commands MATCHES "\"dds-check\"")
  set(_dds_check dds-check)
else()
  set(_dds_check demo)
endif()
add_test(NAME pomnet_dds_check_runs
         COMMAND pomnet ${_dds_check} --samples 5 --timeout 60
                 --profile ${CMAKE_SOURCE_DIR}/deploy/profiles/loopback.xml --domain 97)
set_tests_properties(pomnet_dds_check_runs PROPERTIES TIMEOUT 120 PASS_REGULAR_EXPRESSION "OK, every sample arrived")
