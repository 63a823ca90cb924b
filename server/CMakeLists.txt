# sph-server: the headless networked server. Its sources live beside this file: threads and
# sockets, the command handler, the scene loader (scene files into sph::SceneDesc) and the wire
# encoders (simulation types into messages, wire_encode.h). The simulation library is in sim/
# (added from the top level).
file(GLOB SPH_SERVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(SPH_SERVER_SOURCES)
  list(FILTER SPH_SERVER_SOURCES EXCLUDE REGEX ".*/main\\.cpp$")
  add_library(sph_server_core STATIC ${SPH_SERVER_SOURCES})
  target_include_directories(sph_server_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(sph_server_core PUBLIC sph_common sph_sim PRIVATE OpenMP::OpenMP_CXX)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
    add_executable(sph-server main.cpp)
    target_link_libraries(sph-server PRIVATE sph_server_core)
  endif()
endif()
