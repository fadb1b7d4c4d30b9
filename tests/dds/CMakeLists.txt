pomnet_test(NAME dds_test SOURCES dds_test.cpp DEPS pomnet::dds)
pomnet_test(NAME dds_profile_env_test SOURCES dds_profile_env_test.cpp DEPS pomnet::dds)
