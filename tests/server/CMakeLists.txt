# Server, protocol and sphctl tests. Unit tests for the codec and endpoint checks; end-to-end tests
# start the real sph-server (and sphctl) binaries on ephemeral loopback ports.
add_executable(server_unit_tests codec_test.cpp endpoint_test.cpp command_handler_test.cpp
  protobuf_log_test.cpp net_wants_test.cpp compact_codec_test.cpp mesh_worker_test.cpp
  compact_mesh_test.cpp version_test.cpp)
target_link_libraries(server_unit_tests PRIVATE sph_server_core GTest::gtest_main)
gtest_discover_tests(server_unit_tests)

add_executable(server_e2e_tests
  e2e_frames_test.cpp
  e2e_commands_test.cpp
  e2e_mesh_test.cpp
  e2e_sphctl_test.cpp
  e2e_compact_test.cpp
  e2e_bodies_test.cpp)
target_link_libraries(server_e2e_tests PRIVATE sph_common sph_child_process GTest::gtest_main)
target_compile_definitions(server_e2e_tests PRIVATE
  SPH_SERVER_BIN="$<TARGET_FILE:sph-server>"
  SPHCTL_BIN="$<TARGET_FILE:sphctl>"
  SPH_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
add_dependencies(server_e2e_tests sph-server sphctl)
# Each test starts its own server; none needs more than a few seconds.
gtest_discover_tests(server_e2e_tests PROPERTIES TIMEOUT 60)
