# netbench: the protocol's figures (frame size and cost, step rate against subscribers, set-to-frame
# latency), with the server run in-process over loopback TCP.
add_executable(netbench main.cpp)
target_link_libraries(netbench PRIVATE sph_server_core)
