# sph-export: recordings to VTK XML, PLY and CSV files.
add_library(sph_export STATIC export.cpp)
target_include_directories(sph_export PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sph_export PUBLIC sph_recording sph_common)
add_executable(sph-export main.cpp)
target_link_libraries(sph-export PRIVATE sph_export)
