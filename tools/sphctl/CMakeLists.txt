# sphctl: the scripted command client (shell scripts, tests). sph_sim only for its parameter
# table: `set solver=dfsph` maps a choice's name to its index before it goes on the wire.
add_executable(sphctl main.cpp sphctl_print.cpp)
target_link_libraries(sphctl PRIVATE sph_common sph_sim)
