# Viewer tests. The window-free ones (slider model, camera, session logic) need only
# sph_viewer_core; the end-to-end ones start the real sph-server and sph-viewer binaries.
if(NOT TARGET sph_viewer_core)
  return()  # the viewer was not configured (no SDL2, OpenGL or imgui)
endif()

add_executable(viewer_unit_tests slider_model_test.cpp camera_test.cpp)
target_link_libraries(viewer_unit_tests PRIVATE sph_viewer_core GTest::gtest_main)
gtest_discover_tests(viewer_unit_tests DISCOVERY_TIMEOUT 30)
