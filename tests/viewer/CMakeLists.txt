# Viewer tests. The window-free ones (slider model, camera, session logic) need only
# sph_viewer_core; the end-to-end ones start the real sph-server and sph-viewer binaries.
if(NOT TARGET sph_viewer_core)
  return()  # the viewer was not configured (no SDL2, OpenGL or imgui)
endif()

add_executable(viewer_unit_tests slider_model_test.cpp camera_test.cpp surface_mode_test.cpp
                                 bodies_test.cpp)
target_link_libraries(viewer_unit_tests PRIVATE sph_viewer_core GTest::gtest_main)
# The slider tests build their State with the server's encoder (server/wire_encode.h), as the
# server does; the viewer itself links only sph_common.
if(TARGET sph_server_core)
  target_link_libraries(viewer_unit_tests PRIVATE sph_server_core)
endif()
gtest_discover_tests(viewer_unit_tests DISCOVERY_TIMEOUT 30)

if(NOT TARGET sph-server)
  return()
endif()
pkg_check_modules(STB_TESTS REQUIRED IMPORTED_TARGET stb)
add_executable(viewer_e2e_tests session_e2e_test.cpp screenshot_e2e_test.cpp)
target_link_libraries(viewer_e2e_tests PRIVATE sph_viewer_core sph_child_process PkgConfig::STB_TESTS
                      GTest::gtest_main)
target_compile_definitions(viewer_e2e_tests PRIVATE
  SPH_SERVER_BIN="$<TARGET_FILE:sph-server>"
  SPH_VIEWER_BIN="$<TARGET_FILE:sph-viewer>"
  SPH_VIEWER_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  SPH_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
add_dependencies(viewer_e2e_tests sph-server sph-viewer)
# Each test starts its own server (and viewer); none needs more than ~20 s on a busy machine.
gtest_discover_tests(viewer_e2e_tests DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 90)
