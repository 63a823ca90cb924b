# sphctl: the scripted command client (shell scripts, tests). It knows the parameters only from
# the server's State (choice names included), so it links no simulation code.
add_executable(sphctl main.cpp sphctl_print.cpp sphctl_record.cpp)
target_link_libraries(sphctl PRIVATE sph_common sph_recording)
