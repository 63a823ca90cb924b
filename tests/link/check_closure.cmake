# cmake -DTARGET=t -DCLOSURE=a,b,... -DFORBIDDEN=x,y -P check_closure.cmake
string(REPLACE "," ";" _closure "${CLOSURE}")
string(REPLACE "," ";" _forbidden "${FORBIDDEN}")
foreach(_f IN LISTS _forbidden)
  if(_f IN_LIST _closure)
    message(FATAL_ERROR "${TARGET} links ${_f} (link closure: ${_closure})")
  endif()
endforeach()
message(STATUS "${TARGET} links none of ${_forbidden}")
