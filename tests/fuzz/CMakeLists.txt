# Fuzz targets for everything that parses untrusted bytes (sources and seed corpus in fuzz/).
#
# Every build: each target is linked with fuzz/replay_main.cpp and a ctest test replays the
# committed corpus through it (a regression test; with SPH_SANITIZE=ON it runs under ASan/UBSan).
#
# SPH_FUZZ=ON (needs clang; libclang-rt-14-dev on Debian):
#   cmake -S . -B build-fuzz -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
#         -DSPH_FUZZ=ON -DSPH_BUILD_VIEWER=OFF
#   cmake --build build-fuzz -j2 --target command_fuzzer scene_json_fuzzer frame_fuzzer
# builds libFuzzer binaries (ASan + UBSan; the parsing and command code is compiled again here
# with coverage instrumentation) and adds ctest tests that fuzz each target for
# SPH_FUZZ_SECONDS (default 20 s). New inputs go to the build tree, never into the source corpus.
option(SPH_FUZZ "Build libFuzzer targets (clang) and short fuzzing runs in ctest" OFF)
set(SPH_FUZZ_SECONDS 20 CACHE STRING "Seconds each fuzzer runs in its ctest test")

set(_fuzz_dir ${PROJECT_SOURCE_DIR}/fuzz)
set(_fuzz_targets command scene_json frame)

if(NOT TARGET sph_server_core)
  message(STATUS "Fuzz targets skipped: the server library (server/*.cpp) is not there yet")
  return()
endif()

# The seed writer (run by hand; its output is committed in fuzz/corpus).
add_executable(fuzz_seed_writer ${_fuzz_dir}/seed_writer.cpp)
target_link_libraries(fuzz_seed_writer PRIVATE sph_server_core)

foreach(_t IN LISTS _fuzz_targets)
  add_executable(${_t}_fuzz_replay ${_fuzz_dir}/${_t}_fuzz.cpp ${_fuzz_dir}/fuzz_init.cpp
                                  ${_fuzz_dir}/replay_main.cpp)
  target_include_directories(${_t}_fuzz_replay PRIVATE ${_fuzz_dir})
  target_link_libraries(${_t}_fuzz_replay PRIVATE sph_server_core)
  # fuzz/regressions/<target>/ holds inputs that once crashed (after the fix), if any.
  set(_inputs ${_fuzz_dir}/corpus/${_t})
  if(EXISTS ${_fuzz_dir}/regressions/${_t})
    list(APPEND _inputs ${_fuzz_dir}/regressions/${_t})
  endif()
  add_test(NAME fuzz_corpus_replay.${_t} COMMAND ${_t}_fuzz_replay ${_inputs})
  set_tests_properties(fuzz_corpus_replay.${_t} PROPERTIES TIMEOUT 120)
endforeach()

if(NOT SPH_FUZZ)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "SPH_FUZZ=ON needs clang (libFuzzer): configure with "
                      "-DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14")
endif()

# The code under test, compiled again with coverage instrumentation so libFuzzer can steer by it:
# the shared wire code and the server's command handling (not the simulation kernels, which
# would only slow each input down; they still run, under ASan, through the uninstrumented library).
set(_fuzz_flags -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -g)
get_target_property(_common_sources sph_common SOURCES)
get_target_property(_server_sources sph_server_core SOURCES)
add_library(sph_fuzz_code OBJECT ${_common_sources} ${_server_sources})
target_compile_options(sph_fuzz_code PRIVATE ${_fuzz_flags})
target_include_directories(
  sph_fuzz_code PUBLIC $<TARGET_PROPERTY:sph_common,INCLUDE_DIRECTORIES>
                       $<TARGET_PROPERTY:sph_server_core,INCLUDE_DIRECTORIES>)
target_link_libraries(sph_fuzz_code PUBLIC sph_proto sph_sim PkgConfig::ZMQ Threads::Threads)

foreach(_t IN LISTS _fuzz_targets)
  add_executable(${_t}_fuzzer ${_fuzz_dir}/${_t}_fuzz.cpp ${_fuzz_dir}/fuzz_init.cpp)
  target_include_directories(${_t}_fuzzer PRIVATE ${_fuzz_dir})
  target_compile_options(${_t}_fuzzer PRIVATE ${_fuzz_flags})
  target_link_libraries(${_t}_fuzzer PRIVATE sph_fuzz_code)
  target_link_options(${_t}_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
  # libFuzzer writes new inputs into its first corpus folder: a scratch copy in the build tree.
  set(_work ${CMAKE_CURRENT_BINARY_DIR}/corpus-${_t})
  file(MAKE_DIRECTORY ${_work})
  add_test(NAME fuzz_run.${_t}
           COMMAND $<TARGET_FILE:${_t}_fuzzer> -max_total_time=${SPH_FUZZ_SECONDS} -timeout=10
                   -rss_limit_mb=2048 -print_final_stats=1 ${_work} ${_fuzz_dir}/corpus/${_t})
  set_tests_properties(fuzz_run.${_t} PROPERTIES TIMEOUT 300)
endforeach()
