# Recording, replay and export: the format library on its own, then the real binaries
# (sph-server --record, sphctl record, sph-replay, sph-export) end to end.
add_executable(recording_unit_tests recording_format_test.cpp)
target_link_libraries(recording_unit_tests PRIVATE sph_recording GTest::gtest_main)
gtest_discover_tests(recording_unit_tests)

add_executable(recording_e2e_tests
  e2e_record_replay_test.cpp)
target_include_directories(recording_e2e_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/server)
target_link_libraries(recording_e2e_tests PRIVATE sph_recording sph_child_process GTest::gtest_main)
target_compile_definitions(recording_e2e_tests PRIVATE
  SPH_SERVER_BIN="$<TARGET_FILE:sph-server>"
  SPHCTL_BIN="$<TARGET_FILE:sphctl>"
  SPH_REPLAY_BIN="$<TARGET_FILE:sph-replay>")
add_dependencies(recording_e2e_tests sph-server sphctl sph-replay sph-export sph_python_proto)
gtest_discover_tests(recording_e2e_tests PROPERTIES TIMEOUT 90)

# Exports read back with meshio (python3-meshio, python3-numpy, python3-protobuf: scripts/setup.sh).
if(SPH_PYTHON)
  add_test(NAME recording_export_meshio
    COMMAND ${SPH_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/export_meshio_test.py
            $<TARGET_FILE:sph-server> $<TARGET_FILE:sph-export> ${SPH_PYTHON_GEN_DIR})
  set_tests_properties(recording_export_meshio PROPERTIES TIMEOUT 180)
endif()
