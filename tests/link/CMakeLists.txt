# The clients must not carry the solver: sph-viewer and sphctl link sph_common (codec, topics,
# client, security) and never sph_sim or OpenMP (docs/design.md, "Targets"). Two guards:
#  - link_graph.<target>: the target's link closure, as CMake knows it at configure time, holds
#    neither sph_sim nor OpenMP::OpenMP_CXX;
#  - linked_binary.<target>: the built binary needs no libgomp (ldd) and holds no symbol of the
#    simulation library (nm).
include(${CMAKE_CURRENT_SOURCE_DIR}/link_closure.cmake)

set(_forbidden sph_sim OpenMP::OpenMP_CXX)
set(_clients sphctl)
if(TARGET sph-viewer)
  list(APPEND _clients sph-viewer)
endif()

foreach(_t IN LISTS _clients)
  sph_link_closure(${_t} _closure)
  string(REPLACE ";" "," _closure_arg "${_closure}")
  string(REPLACE ";" "," _forbidden_arg "${_forbidden}")
  add_test(NAME link_graph.${_t}
           COMMAND ${CMAKE_COMMAND} -DTARGET=${_t} "-DCLOSURE=${_closure_arg}"
                   "-DFORBIDDEN=${_forbidden_arg}" -P ${CMAKE_CURRENT_SOURCE_DIR}/check_closure.cmake)
  add_test(NAME linked_binary.${_t}
           COMMAND ${CMAKE_COMMAND} -DBINARY=$<TARGET_FILE:${_t}>
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_binary.cmake)
endforeach()
