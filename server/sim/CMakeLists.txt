# The simulation library: Eigen and OpenMP only (no sockets, no protobuf, no SDL2).
file(GLOB SPH_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(sph_sim STATIC ${SPH_SIM_SOURCES})
target_include_directories(sph_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sph_sim PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX)
target_compile_options(sph_sim PRIVATE -O3)
