# sph-run: the simulation's own runner, printing progress on the built-in default scene or a
# scene file.
add_executable(sph-run main.cpp)
target_link_libraries(sph-run PRIVATE sph_server_core)
