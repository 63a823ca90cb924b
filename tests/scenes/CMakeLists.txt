add_executable(scene_loader_test scene_loader_test.cpp)
target_link_libraries(scene_loader_test PRIVATE sph_common GTest::gtest_main)
target_compile_definitions(scene_loader_test PRIVATE SPH_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
gtest_discover_tests(scene_loader_test)
