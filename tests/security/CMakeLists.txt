# Security: key files, the exposure rule, the ZAP handler over real sockets, and (when the server is
# built) end-to-end tests against sph-server.
add_executable(security_unit_test curve_keys_test.cpp exposure_policy_test.cpp
                                  zap_handler_test.cpp)
target_include_directories(security_unit_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(security_unit_test PRIVATE sph_common GTest::gtest_main)
gtest_discover_tests(security_unit_test TEST_PREFIX "security.")

# End-to-end: the real sph-server and sphctl, run through tests/server/process.h
# (tools/support/child_process.h).
if(TARGET sph-server AND TARGET sphctl)
  add_executable(security_e2e_test server_security_test.cpp server_restart_test.cpp)
  target_include_directories(security_e2e_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                                                       ${PROJECT_SOURCE_DIR}/tests/server)
  target_link_libraries(security_e2e_test PRIVATE sph_common sph_child_process GTest::gtest_main)
  target_compile_definitions(security_e2e_test PRIVATE SPH_SERVER_BIN="$<TARGET_FILE:sph-server>"
                                                       SPHCTL_BIN="$<TARGET_FILE:sphctl>")
  add_dependencies(security_e2e_test sph-server sphctl)
  gtest_discover_tests(security_e2e_test TEST_PREFIX "security." PROPERTIES TIMEOUT 90)
endif()

# A quick soak (about 45 s): 32 clients against a CURVE server, a quarter of them watch-only. The
# step rate is reported, not checked (tests never fail on a slow machine); the full run with the
# rate check is `sph-soak --seconds 300` (figures in docs/remote.md).
if(TARGET sph-soak)
  add_test(NAME soak_quick COMMAND sph-soak --curve --seconds 30 --baseline-seconds 8
                                   --clients 32 --particles 2000 --no-rate-check)
  set_tests_properties(soak_quick PROPERTIES TIMEOUT 180)
endif()

# The viewer's session core with keys (only when the viewer is built).
if(TARGET sph_viewer_core AND TARGET sph-server)
  add_executable(security_viewer_test viewer_keys_test.cpp)
  target_include_directories(security_viewer_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                                                          ${PROJECT_SOURCE_DIR}/tests/server)
  target_link_libraries(security_viewer_test PRIVATE sph_viewer_core sph_child_process GTest::gtest_main)
  target_compile_definitions(security_viewer_test PRIVATE
                             SPH_SERVER_BIN="$<TARGET_FILE:sph-server>")
  add_dependencies(security_viewer_test sph-server)
  gtest_discover_tests(security_viewer_test TEST_PREFIX "security." PROPERTIES TIMEOUT 60)
endif()
