# sph-soak: bounded soak test of sph-server on loopback (32 misbehaving clients, step rate, memory,
# command outcomes). A quick run is registered with ctest in tests/security.
if(TARGET sph-server)
  file(GLOB SPH_SOAK_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  add_executable(sph-soak ${SPH_SOAK_SOURCES})
  target_link_libraries(sph-soak PRIVATE sph_common sph_child_process)
  target_compile_definitions(sph-soak PRIVATE SPH_SERVER_BIN="$<TARGET_FILE:sph-server>"
                                              SPH_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
  add_dependencies(sph-soak sph-server)
endif()
