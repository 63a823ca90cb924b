# sph-relay end to end: the real server, relay and sphctl (keygen) on loopback.
add_executable(relay_tests relay_test.cpp)
target_include_directories(relay_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/server)
target_link_libraries(relay_tests PRIVATE sph_common sph_child_process GTest::gtest_main)
target_compile_definitions(relay_tests PRIVATE
  SPH_SERVER_BIN="$<TARGET_FILE:sph-server>"
  SPHCTL_BIN="$<TARGET_FILE:sphctl>"
  SPH_RELAY_BIN="$<TARGET_FILE:sph-relay>")
add_dependencies(relay_tests sph-server sphctl sph-relay)
gtest_discover_tests(relay_tests PROPERTIES TIMEOUT 90)
