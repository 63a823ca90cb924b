# What server, viewer and tools share: the scene loader, the wire codec, topics and endpoints,
# the command client. The only place (with the server) that touches generated message types.
file(GLOB SPH_COMMON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(sph_common STATIC ${SPH_COMMON_SOURCES})
target_include_directories(sph_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CPPZMQ_INCLUDE_DIR})
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
target_link_libraries(sph_common PUBLIC sph_proto sph_sim PkgConfig::ZMQ Threads::Threads
  PRIVATE PkgConfig::ZSTD)
