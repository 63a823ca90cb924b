# sph-relay: one server subscription fanned out to many viewers.
add_library(sph_relay STATIC relay.cpp)
target_include_directories(sph_relay PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sph_relay PUBLIC sph_common PRIVATE sph_recording)
add_executable(sph-relay main.cpp)
target_link_libraries(sph-relay PRIVATE sph_relay)
add_executable(sph-relay-bench relay_bench.cpp)
target_link_libraries(sph-relay-bench PRIVATE sph_recording)
