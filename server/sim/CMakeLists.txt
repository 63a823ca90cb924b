# The simulation library: Eigen and OpenMP only (no sockets, no protobuf, no SDL2).
# Its public headers are in include/sph/ (consumers write #include "sph/simulation.h"); every other
# header here is private to the library.
file(GLOB SPH_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(sph_sim STATIC ${SPH_SIM_SOURCES})
target_include_directories(sph_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sph_sim PUBLIC Eigen3::Eigen PRIVATE OpenMP::OpenMP_CXX)
target_compile_options(sph_sim PRIVATE -O3)

# White-box access for the library's own unit tests (kernels, grid, lattice, calibration): the
# private headers. Nothing but tests links this.
add_library(sph_sim_internals INTERFACE)
target_include_directories(sph_sim_internals INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sph_sim_internals INTERFACE sph_sim OpenMP::OpenMP_CXX)
