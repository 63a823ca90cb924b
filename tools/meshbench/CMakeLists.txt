# meshbench: times the surface mesher on a developed dam break (the simulation library only).
find_package(CLI11 REQUIRED)
add_executable(sph-meshbench main.cpp)
target_link_libraries(sph-meshbench PRIVATE sph_sim CLI11::CLI11 OpenMP::OpenMP_CXX)
