# Security: key files, the exposure rule, the ZAP handler over real sockets, and (when the server is
# built) end-to-end tests against sph-server.
add_executable(security_unit_test curve_keys_test.cpp exposure_policy_test.cpp
                                  zap_handler_test.cpp)
target_include_directories(security_unit_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(security_unit_test PRIVATE sph_common GTest::gtest_main)
gtest_discover_tests(security_unit_test)
