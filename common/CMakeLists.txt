# The client side that viewer, sphctl and server share: the wire codec of frames (common/codec.h),
# topics, the command client and CURVE security. It does not link the simulation library: what a
# client knows of parameters comes from the server's State message. The generated message types
# (sph_proto) are part of its public interface, so clients (the viewer's slider model, sphctl)
# read State, ParticleFrame and MeshFrame messages directly. tests/link/ fails the build's tests
# if sph-viewer or sphctl link sph_sim or OpenMP again.
file(GLOB SPH_COMMON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(sph_common STATIC ${SPH_COMMON_SOURCES})
target_include_directories(sph_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CPPZMQ_INCLUDE_DIR})
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
target_link_libraries(sph_common PUBLIC sph_proto PkgConfig::ZMQ Threads::Threads
  PRIVATE PkgConfig::ZSTD)
