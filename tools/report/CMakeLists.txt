# sph-report: error against run time, stability suite, stages left out. The cases and measures are
# a library so that tests/report can run them directly.
find_package(CLI11 REQUIRED)
file(GLOB SPH_REPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM SPH_REPORT_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(sph_report STATIC ${SPH_REPORT_SOURCES})
target_include_directories(sph_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sph_report PUBLIC sph_server_core sph_child_process)
target_compile_definitions(sph_report PUBLIC
  SPH_REPORT_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  SPH_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_executable(sph-report main.cpp)
target_link_libraries(sph-report PRIVATE sph_report CLI11::CLI11)
