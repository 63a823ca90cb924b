# The recording format (docs/recording.md): writer, reader and the threaded recorder that
# sph-server --record, sphctl record, sph-replay and sph-export share.
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
add_library(sph_recording STATIC recording.cpp recorder.cpp)
target_include_directories(sph_recording PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sph_recording PUBLIC sph_common PRIVATE PkgConfig::ZSTD)
add_executable(sph-record-bench record_bench.cpp)
target_link_libraries(sph-record-bench PRIVATE sph_recording)
