# The Python client (sph_client.py) and the Python code protoc generates from proto/ into this
# build folder (gen/), which the module and the Python tests import. Needs python3; the module
# needs python3-zmq and python3-protobuf (scripts/setup.sh), numpy optionally.
find_package(Python3 COMPONENTS Interpreter)
# The Python that runs the client and its tests: the first of the system's python3 (where the
# Debian packages install) and the one CMake found that imports zmq, google.protobuf and numpy.
set(SPH_PYTHON "" CACHE INTERNAL "python3 with zmq, protobuf and numpy")
foreach(_py /usr/bin/python3 ${Python3_EXECUTABLE})
  if(NOT SPH_PYTHON AND EXISTS ${_py})
    execute_process(COMMAND ${_py} -c "import zmq, google.protobuf, numpy"
                    RESULT_VARIABLE _rc OUTPUT_QUIET ERROR_QUIET)
    if(_rc EQUAL 0)
      set(SPH_PYTHON ${_py} CACHE INTERNAL "python3 with zmq, protobuf and numpy")
    endif()
  endif()
endforeach()
if(NOT SPH_PYTHON)
  message(WARNING "no python3 with zmq, google.protobuf and numpy (scripts/setup.sh test): "
                  "the Python client's and the export tests are not added")
endif()
set(SPH_PYTHON_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/gen CACHE INTERNAL "generated Python protobuf code")
set(_protos ${PROJECT_SOURCE_DIR}/proto/sph.proto ${PROJECT_SOURCE_DIR}/proto/scene.proto)
add_custom_command(
  OUTPUT ${SPH_PYTHON_GEN_DIR}/sph_pb2.py ${SPH_PYTHON_GEN_DIR}/scene_pb2.py
  COMMAND ${CMAKE_COMMAND} -E make_directory ${SPH_PYTHON_GEN_DIR}
  COMMAND protobuf::protoc --python_out=${SPH_PYTHON_GEN_DIR} -I ${PROJECT_SOURCE_DIR}/proto
          ${_protos}
  DEPENDS ${_protos}
  COMMENT "Generating Python protobuf code from proto/")
add_custom_target(sph_python_proto ALL
  DEPENDS ${SPH_PYTHON_GEN_DIR}/sph_pb2.py ${SPH_PYTHON_GEN_DIR}/scene_pb2.py)
