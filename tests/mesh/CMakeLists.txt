# Surface mesh (marching cubes) tests: the library only, particles placed by the tests themselves.
add_executable(mesh_tests
  mesh_checks.cpp
  marching_cubes_tables_test.cpp
  mesh_check_test.cpp
  surface_mesh_test.cpp)
target_link_libraries(mesh_tests PRIVATE sph_sim_internals GTest::gtest_main)
gtest_discover_tests(mesh_tests)

# Its own executable: it replaces the global operator new to count allocations.
add_executable(mesh_alloc_tests mesh_checks.cpp surface_mesh_alloc_test.cpp)
target_link_libraries(mesh_alloc_tests PRIVATE sph_sim_internals GTest::gtest_main)
gtest_discover_tests(mesh_alloc_tests)

# On the solver's output (links the whole simulation library).
add_executable(mesh_sim_tests dam_break_mesh_test.cpp)
target_link_libraries(mesh_sim_tests PRIVATE sph_sim_internals GTest::gtest_main)
gtest_discover_tests(mesh_sim_tests)
