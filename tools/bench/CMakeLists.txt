# sph-bench: particle-steps per second and time per stage on the dam break.
add_executable(sph-bench main.cpp)
target_link_libraries(sph-bench PRIVATE sph_sim OpenMP::OpenMP_CXX)
