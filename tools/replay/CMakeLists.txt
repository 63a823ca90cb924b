# sph-replay: serves a recording on the server's topics and command protocol.
add_library(sph_replay STATIC replay.cpp)
target_include_directories(sph_replay PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sph_replay PUBLIC sph_recording sph_common)
add_executable(sph-replay main.cpp)
target_link_libraries(sph-replay PRIVATE sph_replay)
