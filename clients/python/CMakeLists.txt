# The Python client (sph_client.py) and the Python code protoc generates from proto/ into this
# build folder (gen/), which the module and the Python tests import. Needs python3; the module
# needs python3-zmq and python3-protobuf (scripts/setup.sh), numpy optionally.
find_package(Python3 COMPONENTS Interpreter)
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
