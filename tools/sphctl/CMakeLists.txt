# sphctl: the scripted command client (shell scripts, tests).
add_executable(sphctl main.cpp sphctl_print.cpp sphctl_record.cpp)
target_link_libraries(sphctl PRIVATE sph_common sph_recording)
