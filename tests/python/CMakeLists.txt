# The Python client against the real sph-server (python3-zmq, python3-protobuf, python3-numpy).
if(SPH_PYTHON)
  add_test(NAME python_client
    COMMAND ${SPH_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/client_test.py
            $<TARGET_FILE:sph-server> $<TARGET_FILE:sphctl> ${PROJECT_SOURCE_DIR}/scenes
            ${PROJECT_SOURCE_DIR}/clients/python ${SPH_PYTHON_GEN_DIR})
  set_tests_properties(python_client PROPERTIES TIMEOUT 180)
endif()
