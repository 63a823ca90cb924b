# sph_child_process: the one fork/exec helper, shared by the tests (tests/server, tests/viewer,
# tests/security, tests/report) and the tools that run other programs (sph-report runs its cases
# as children, sph-soak runs sph-server). POSIX only; no project dependencies.
add_library(sph_child_process STATIC child_process.cpp)
target_include_directories(sph_child_process PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
